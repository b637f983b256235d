"""Chase-and-capture planning (P&M §IV.1, Eq. 40-43): parabolic profiles, the chase plan,
quintic task-space segments."""
