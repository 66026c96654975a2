source_dataset: "/data/V1_01"
cameras:
  - camera: "cam0"
    shift_ms: 12.5
    shift_ns: 12500000
    td_change_ms: -12.5
  - camera: "cam1"
    shift_ms: 0
    shift_ns: 0
    td_change_ms: 0
