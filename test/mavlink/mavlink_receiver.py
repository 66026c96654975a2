"""The loopback test's receiver and checks, with pymavlink (an independent MAVLink decoder).

  mavlink_receiver.py listen PORT_FILE STOP_FILE OUT_JSON
      binds 127.0.0.1 on a free port (written to PORT_FILE), decodes every datagram, and once
      STOP_FILE exists and nothing arrived for 1 s writes the decoded ODOMETRY fields to OUT_JSON.
  mavlink_receiver.py check OUT_JSON RUN_DIR
      checks the messages against vio_mavlink's outputs in RUN_DIR (mavlink.json, propagated.tum,
      trajectory.tum), converting NED / FRD back to our frames with its own formulas:
      x_w = east, y_w = north, z_w = -down; R_w_b = R_w_ned * R_ned_frd * R_frd_b, R_frd_b = diag(1, -1, -1).
"""
import bisect
import json
import math
import os
import socket
import sys
import time

from pymavlink.dialects.v20 import common as mavlink2


def listen(port_file, stop_file, out_json):
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)  # best effort: bursts while a frame is solved
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(0.2)
    with open(port_file + ".tmp", "w") as f:
        f.write(str(sock.getsockname()[1]))
    os.rename(port_file + ".tmp", port_file)
    mav = mavlink2.MAVLink(None)
    messages, other, bad = [], 0, 0
    last = time.monotonic()
    while not (os.path.exists(stop_file) and time.monotonic() - last > 1.0):
        try:
            data = sock.recv(65536)
        except socket.timeout:
            continue
        last = time.monotonic()
        try:
            decoded = mav.parse_buffer(data) or []
        except mavlink2.MAVError:
            bad += 1
            continue
        for m in decoded:
            if m.get_msgId() != mavlink2.MAVLINK_MSG_ID_ODOMETRY:
                other += 1
                continue
            messages.append({
                "seq": m.get_seq(), "sys": m.get_srcSystem(), "comp": m.get_srcComponent(),
                "time_usec": m.time_usec, "frame_id": m.frame_id, "child_frame_id": m.child_frame_id,
                "x": m.x, "y": m.y, "z": m.z, "q": list(m.q), "v": [m.vx, m.vy, m.vz],
                "cov0": m.pose_covariance[0], "cov15": m.pose_covariance[15], "reset_counter": m.reset_counter,
                "estimator_type": m.estimator_type, "quality": m.quality, "mavlink2": m.get_header().mlen > 0,
            })
    with open(out_json, "w") as f:
        json.dump({"messages": messages, "other": other, "bad": bad}, f)


def quat_to_matrix(w, x, y, z):
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def rotation_angle(a, b):
    """Angle of a^T b (rad)."""
    r = matmul([list(col) for col in zip(*a)], b)
    c = max(-1.0, min(1.0, (r[0][0] + r[1][1] + r[2][2] - 1) / 2))
    return math.acos(c)


R_W_NED = [[0, 1, 0], [1, 0, 0], [0, 0, -1]]  # its own inverse
R_FRD_B = [[1, 0, 0], [0, -1, 0], [0, 0, -1]]


def to_world(m):
    """(p_w_b, R_w_b) from one message."""
    p = [m["y"], m["x"], -m["z"]]
    return p, matmul(matmul(R_W_NED, quat_to_matrix(*m["q"])), R_FRD_B)


def read_tum(path):
    rows = []
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        t, px, py, pz, qx, qy, qz, qw = line.split()
        sec, _, frac = t.partition(".")
        t_ns = int(sec) * 10**9 + int((frac + "000000000")[:9])
        rows.append((t_ns, [float(px), float(py), float(pz)], quat_to_matrix(float(qw), float(qx), float(qy), float(qz))))
    return rows


def check(out_json, run_dir):
    received = json.load(open(out_json))
    msgs = received["messages"]
    summary = json.load(open(os.path.join(run_dir, "mavlink.json")))
    sent = read_tum(os.path.join(run_dir, "propagated.tum"))
    trajectory = read_tum(os.path.join(run_dir, "trajectory.tum"))
    assert received["bad"] == 0 and received["other"] == 0, received
    assert len(msgs) > 500, "too few messages: %d" % len(msgs)
    assert len(msgs) == summary["messages_sent"] == len(sent), (len(msgs), summary["messages_sent"], len(sent))
    for m in msgs:
        assert m["mavlink2"] and m["sys"] == 1 and m["comp"] == 197, m
        assert m["frame_id"] == mavlink2.MAV_FRAME_LOCAL_NED and m["child_frame_id"] == mavlink2.MAV_FRAME_BODY_FRD, m
        assert m["estimator_type"] == mavlink2.MAV_ESTIMATOR_TYPE_VIO, m
        # pose_covariance: the upper triangle of [x, y, z, roll, pitch, yaw]; 0 is var(x), 15 var(roll).
        assert m["cov0"] > 0 and m["cov15"] > 0, "no finite covariance: %s, %s" % (m["cov0"], m["cov15"])
        assert 1 <= m["quality"] <= 100, m["quality"]
    stamps = [m["time_usec"] for m in msgs]
    assert all(b > a for a, b in zip(stamps, stamps[1:])), "time_usec not strictly increasing"
    resets = [m["reset_counter"] for m in msgs]
    assert all(b >= a for a, b in zip(resets, resets[1:])), "reset_counter went down"
    assert resets[0] == 0 and resets[-1] == summary["resets"], (resets[0], resets[-1], summary["resets"])

    # Every message is the state vio_mavlink sent, after the frame change back.
    worst_p = worst_r = 0.0
    for m, (t_ns, p, R) in zip(msgs, sent):
        assert abs(m["time_usec"] * 1000 - t_ns) < 1000, (m["time_usec"], t_ns)
        p_m, R_m = to_world(m)
        worst_p = max(worst_p, max(abs(a - b) for a, b in zip(p_m, p)))
        worst_r = max(worst_r, rotation_angle(R_m, R))
    assert worst_p < 1e-4 * (1 + max(abs(c) for _, p, _ in sent for c in p)), worst_p
    assert worst_r < 1e-5, worst_r

    # And the frame states of trajectory.tum inside the stream of messages (none before a
    # hand-over: the frames queued for the initializer are solved at once then, and the stream
    # starts at the newest IMU sample): the message nearest in time (IMU samples 5 ms apart).
    times = [m["time_usec"] * 1000 for m in msgs]
    inside, far_p, far_r = 0, 0.0, 0.0
    for t_ns, p, R in trajectory:
        k = bisect.bisect_left(times, t_ns)
        if k == 0 or k == len(times) or times[k] - times[k - 1] > 5.1e6:
            continue
        inside += 1
        best = k if times[k] - t_ns < t_ns - times[k - 1] else k - 1
        p_m, R_m = to_world(msgs[best])
        far_p = max(far_p, math.dist(p_m, p))
        far_r = max(far_r, rotation_angle(R_m, R))
    assert inside >= 0.7 * len(trajectory), (inside, len(trajectory))
    assert far_p < 0.05 and far_r < math.radians(1.0), (far_p, math.degrees(far_r))
    print("loopback: %d ODOMETRY messages decoded, all equal to the states sent (worst %.1e m, %.1e rad); "
          "%d of %d frame states (those inside the stream) within %.3f m / %.3f deg of the nearest message; reset_counter 0 -> %d; "
          "quality %d..%d" % (len(msgs), worst_p, worst_r, inside, len(trajectory), far_p, math.degrees(far_r),
                              resets[-1], min(m["quality"] for m in msgs), max(m["quality"] for m in msgs)))


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "listen":
        listen(*sys.argv[2:])
    elif len(sys.argv) == 4 and sys.argv[1] == "check":
        check(*sys.argv[2:])
    else:
        sys.exit(__doc__)
