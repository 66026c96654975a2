frontend:
  max_features: 100
initializer:
  keyframes:
    min_keyframes: 5
backend:
  estimator:
    max_solver_time_s: 0
