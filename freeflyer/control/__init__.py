"""Controllers: shared task-space machinery (gains, allocation, saturation), MB1, MB2, TJ
(P&M Eq. 20-37) and U&Y's free-floating rate control (RMRC with J*, counter momentum)."""
