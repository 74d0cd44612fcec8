#!/usr/bin/env python3
"""A minimal trimo client in Python: how to connect a body tracker that
trimo does not link (for example the Kinect SDK from C# or Python).

It connects, sends the handshake, answers the server's clock-sync
requests and streams body frames of one standing person (a fixed pose
with a little sway) for a few seconds. With --replay it is a sensor with
depth: it replays one sensor of a trimo recording made by `trimo simulate
--depth-every N` (body and depth frames at their capture instants in the
scene, from --epoch-ns on this machine's CLOCK_MONOTONIC, or from the
instant a script writes in --epoch-file), and while the
server calibrates and asks for depth frames, sends it the frame nearest
each instant it asks for, so that the server finds the wand in them.

Needs the Python protobuf package (Debian: python3-protobuf) and the
messages generated from src/trimo/protocol/trimo.proto:

    protoc --python_out=DIR -I src/trimo/protocol src/trimo/protocol/trimo.proto
    python3 examples/python_client.py --pb DIR --port 7300 --token T --sensor 9
"""
import argparse
import math
import os
import select
import socket
import struct
import sys
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--pb", required=True, help="folder with the generated trimo_pb2.py")
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=7300)
    ap.add_argument("--token", required=True)
    ap.add_argument("--sensor", type=int, default=1, help="this client's sensor id")
    ap.add_argument("--seconds", type=float, default=3.0,
                    help="how long to stream the standing person")
    ap.add_argument("--replay", help="trimo recording to replay one sensor of")
    ap.add_argument("--epoch-ns", type=int, default=None,
                    help="--replay: CLOCK_MONOTONIC instant of the scene's time 0 "
                         "(default: now)")
    ap.add_argument("--epoch-file",
                    help="--replay: wait for this file to hold the epoch (ns and a "
                         "newline), connected meanwhile")
    args = ap.parse_args()
    sys.path.insert(0, args.pb)
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import trimo_pb2 as pb
    replay = None
    if args.replay:
        from trimo_replay import SensorReplay, read_epoch, restamped
        replay = SensorReplay(args.replay, args.sensor, pb)

    # The client's own clock: nanoseconds of its monotonic clock.
    def now_ns():
        return time.monotonic_ns()

    sock = socket.create_connection((args.host, args.port), timeout=10)
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)

    def send(envelope):
        data = envelope.SerializeToString()
        sock.sendall(struct.pack("<I", len(data)) + data)

    buffer = b""
    closed = False

    def receive_ready():
        """Every complete message already received (the server's last
        ones too, once it has closed the connection)."""
        nonlocal buffer, closed
        messages = []
        while not closed and select.select([sock], [], [], 0)[0]:
            chunk = sock.recv(65536)
            if not chunk:
                closed = True
                break
            buffer += chunk
        while len(buffer) >= 4:
            (length,) = struct.unpack("<I", buffer[:4])
            if len(buffer) < 4 + length:
                break
            m = pb.Envelope()
            m.ParseFromString(buffer[4:4 + length])
            buffer = buffer[4 + length:]
            messages.append(m)
        return messages

    hello = pb.Envelope()
    hello.handshake.protocol_version = 1
    hello.handshake.token = args.token
    hello.handshake.sensor_id = args.sensor
    hello.handshake.client_name = "python-example"
    hello.handshake.sensor.model = "example"
    if replay:
        # A sensor with depth that does not find the wand itself: the
        # server does, in its depth frames, with these intrinsics.
        hello.handshake.sensor.CopyFrom(replay.description)
        hello.handshake.sends_depth = True
        hello.handshake.detects_wand = False
    send(hello)

    # What the server asked for with its last START_CALIBRATION: depth
    # frames at its instants grid + k * period (this clock), each the first
    # frame within half a frame period of one.
    calibration = {"depth": False, "grid": 0, "period": 0, "next": 0}
    half_frame_ns = 1e9 / 30 / 2

    def depth_wanted(t_ns):
        c = calibration
        if not c["depth"]:
            return False
        if c["grid"] == 0:
            c["grid"] = c["next"] = t_ns
        if t_ns < c["next"] - half_frame_ns:
            return False
        slot = math.floor((t_ns - c["grid"] + half_frame_ns) / c["period"])
        c["next"] = c["grid"] + (slot + 1) * c["period"]
        return True

    # A standing person 2.5 m in front of the sensor (camera space).
    pose = [(0.0, -0.1, 2.5)] * 25
    start = now_ns()
    sequence = 0
    replies = 0
    accepted = False
    next_frame = start
    replay_index = 0
    epoch = args.epoch_ns
    if epoch is None and not args.epoch_file:
        epoch = start
    depth_sent = 0
    shut_down = False

    def streaming():
        if replay:
            return replay_index < len(replay.frames)
        return now_ns() - start < args.seconds * 1e9

    while streaming():
        for m in receive_ready():
            kind = m.WhichOneof("kind")
            if kind == "handshake_reply":
                if not m.handshake_reply.accepted:
                    raise SystemExit("refused: " + m.handshake_reply.reason)
                accepted = True
            elif kind == "error":
                if m.error.code == pb.Error.SERVER_SHUTDOWN:
                    shut_down = True
                    break
                raise SystemExit("server error: " + m.error.message)
            elif kind == "command":
                c = m.command
                if c.kind == pb.Command.START_CALIBRATION:
                    calibration["depth"] = c.wand_input == pb.DEPTH_FRAMES and \
                        c.depth_rate_hz > 0
                    if calibration["depth"]:
                        calibration["grid"] = calibration["next"] = c.depth_grid_client_ns
                        calibration["period"] = 1e9 / c.depth_rate_hz
                elif c.kind == pb.Command.STOP_CALIBRATION:
                    calibration["depth"] = False
                elif c.kind == pb.Command.SHUTDOWN:
                    shut_down = True
                    break
            elif kind == "time_sync_request":
                r = pb.Envelope()
                r.time_sync_reply.t2_client_ns = now_ns()
                r.time_sync_reply.sequence = m.time_sync_request.sequence
                r.time_sync_reply.t1_server_ns = m.time_sync_request.t1_server_ns
                r.time_sync_reply.t3_client_ns = now_ns()
                send(r)
                replies += 1
        if shut_down:
            break
        if closed:
            raise SystemExit("server closed the connection")
        if replay and epoch is None:
            epoch = read_epoch(args.epoch_file)
        if replay and accepted and epoch is not None:
            # Every frame due by now, stamped with its instant on this clock.
            while replay_index < len(replay.frames):
                t_scene, m = replay.frames[replay_index]
                due = epoch + t_scene
                if due > now_ns():
                    break
                replay_index += 1
                if m.WhichOneof("kind") == "depth_frame" and not depth_wanted(due):
                    continue
                send(restamped(m, due, args.sensor))
                if m.WhichOneof("kind") == "depth_frame":
                    depth_sent += 1
                else:
                    sequence += 1
        elif not replay and accepted and now_ns() >= next_frame:
            f = pb.Envelope()
            f.body_frame.sensor_id = args.sensor
            f.body_frame.t_client_ns = now_ns()
            f.body_frame.sequence = sequence
            body = f.body_frame.bodies.add()
            body.tracking_id = 1
            sway = 0.02 * math.sin(sequence / 10.0)
            for x, y, z in pose:
                j = body.joints.add()
                j.position.x, j.position.y, j.position.z = x + sway, y, z
                j.state = pb.TRACKED
            send(f)
            sequence += 1
            next_frame += 33_333_333
        time.sleep(0.002)
    sock.close()
    print("sent %d body frames and %d depth frames, answered %d clock syncs"
          % (sequence, depth_sent, replies))


if __name__ == "__main__":
    main()
