"""Reading vio_run's summary.json (shared by tools/run/sweep/shift_sweep.sh and tools/real_imu)."""


def get(d, *keys):
    """d[k0][k1]..., or None where a key is missing or null."""
    for k in keys:
        if not isinstance(d, dict) or d.get(k) is None:
            return None
        d = d[k]
    return d
