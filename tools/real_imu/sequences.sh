# Sourced by the scripts that render EuRoC-motion sequences and keep them between runs
# (SEQUENCES_DIR): tools/real_imu/real_imu_table.sh and tools/faults/fault_table.sh. One definition
# of each sequence, rendered with configs/sim/euroc_room_realistic.yaml (image noise, blur, exposure
# changes), true td = 0:
#   V1_01_real  whole V1_01: vio_sim --imu_from euroc_micro/mav0/imu0 along its vicon2gt groundtruth
#               fused with that IMU (vio/sim/groundtruth_fusion.h; the same for V1_02_real)
#   V1_01_sim   the same motion (knots 0.05 s) with the simulated IMU (ADIS16448 white noise + walk)
#   V1_02_real  39 s of V1_02: --imu_from kimera_online_alignment/mav0/imu0 along gt0 (40 Hz)
#   V1_02_sim   the same motion (knots 0.025 s) with the simulated IMU
# Paths are relative to the project root, where the scripts run.

# vio_sim arguments of a sequence name.
sim_args() {
  local data=../shared/data
  local v101_gt=$data/euroc_micro/mav0/state_groundtruth_estimate0/data.csv
  local v102_gt=$data/kimera_online_alignment/mav0/gt0/data.csv
  case $1 in
    V1_01_real) echo "--trajectory $v101_gt --imu_from $data/euroc_micro/mav0/imu0/data.csv" ;;
    V1_01_sim) echo "--trajectory $v101_gt --knot_spacing_s 0.05" ;;
    V1_02_real) echo "--trajectory $v102_gt --duration_s 38.9 --imu_from $data/kimera_online_alignment/mav0/imu0/data.csv" ;;
    V1_02_sim) echo "--trajectory $v102_gt --duration_s 38.9 --knot_spacing_s 0.025" ;;
    *) echo "unknown sequence '$1'" >&2; return 1 ;;
  esac
}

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

# ensure_rendered BUILD_DIR SEQUENCES_DIR NAME: renders SEQUENCES_DIR/NAME unless needs_render says
# it is there; exits the calling script when vio_sim fails (its log: SEQUENCES_DIR/render_NAME.log).
ensure_rendered() {
  local build=$1 sequences_dir=$2 name=$3
  local root=$sequences_dir/$name
  needs_render "$root" || return 0
  echo "$(date -u +%H:%M:%S) rendering $name into $root" >&2
  rm -rf "$root.partial" "$root"
  # shellcheck disable=SC2046
  nice -n 5 "$build/tools/sim/vio_sim" --scenario configs/sim/euroc_room_realistic.yaml $(sim_args "$name") \
    --td_ms 0 --seed 1 --out "$root.partial" > "$sequences_dir/render_$name.log" 2>&1 ||
    { echo "render of $name failed, see $sequences_dir/render_$name.log" >&2; exit 1; }
  mv "$root.partial" "$root"
}
