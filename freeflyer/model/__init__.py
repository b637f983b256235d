"""The model layer: robot description (YAML -> data), barycentric kinematics, the papers'
dynamics (P&M Eq. 8-19, U&Y Eq. 15-20) and their recursive fast path, code generation and the
public :class:`Robot`."""
