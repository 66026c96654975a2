# Sourced by the scripts that keep rendered sequences between runs (SEQUENCES_DIR).
# needs_render ROOT: true when ROOT holds no finished render, or a hybrid (vio_sim --imu_from)
# rendered before its motion was fused with the IMU (session 15): such a hybrid's images are
# smoother than its IMU and every trajectory on it comes out about 2 % too small on V1_01.
needs_render() {
  local root=$1
  [[ ! -f $root/mav0/truth.yaml ]] && return 0
  if [[ -f $root/mav0/imu_from.yaml ]] && ! grep -q '^fused_with_imu: true' "$root/mav0/imu_from.yaml"; then
    echo "$root: a hybrid rendered before the IMU fusion, rendering it again" >&2
    return 0
  fi
  return 1
}
