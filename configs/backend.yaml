# Sliding-window backend (vio::BackendOptions). Absent keys keep these defaults; unknown keys are errors.
backend:
  marginalization:
    # Eigenvalues of the Jacobi-scaled (unit-diagonal) Hessians at or below this fraction of the
    # largest count as zero: dropped from the pseudo-inverse of the marginalized block and from the
    # prior's rows. Numerical zeros (e.g. the yaw/position gauge of VIO) are ~1e-16 of the
    # largest; genuine information lies well above the default.
    relative_eigenvalue_threshold: 1.0e-10
