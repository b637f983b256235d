"""Controllers: the controller protocol and the ``_target_`` resolver (:mod:`freeflyer.control.protocol`),
shared task-space machinery (gains per output group, allocation, saturation), MB1, MB2, TJ
(P&M Eq. 20-37) and U&Y's free-floating rate control (RMRC with J*, counter momentum)."""
