#!/usr/bin/env python3
"""A bridge for `trimo client --source pipe`: writes a sensor's messages to
standard output in the wire's framing, and trimo's client does the rest
(the connection, clock sync, heartbeats, reconnections, and sending depth
frames only while the server calibrates and asks for them).

A real bridge reads its vendor's SDK (docs/bridges.md says what to send
for each); this one replays one sensor of a trimo recording made by
`trimo simulate --depth-every N`, as if the sensor captured each frame
now: frame by frame at its capture instant in the scene, from --epoch-ns
on this machine's CLOCK_MONOTONIC, stamped with that clock. Several
bridges given the same epoch replay one scene together; with
--epoch-file, each waits (its description already sent) until the file
holds the epoch, so that a script can start the scene once the server
calibrates.

    python3 examples/pipe_bridge.py --pb DIR --recording cal.trec --sensor 2 \\
        --epoch-ns $(python3 -c 'import time; print(time.monotonic_ns())') |
      trimo client --source pipe --sensor-id 2 --server HOST:PORT

Needs the Python protobuf package (Debian: python3-protobuf) and the
messages generated from src/trimo/protocol/trimo.proto:

    protoc --python_out=DIR -I src/trimo/protocol src/trimo/protocol/trimo.proto
"""
import argparse
import os
import struct
import sys
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--pb", required=True, help="folder with the generated trimo_pb2.py")
    ap.add_argument("--recording", required=True, help="trimo recording to replay")
    ap.add_argument("--sensor", type=int, required=True, help="which of its sensors")
    ap.add_argument("--epoch-ns", type=int, default=None,
                    help="CLOCK_MONOTONIC instant of the scene's time 0 (default: now)")
    ap.add_argument("--epoch-file",
                    help="wait for this file to hold the epoch (ns and a newline)")
    args = ap.parse_args()
    sys.path.insert(0, args.pb)
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import trimo_pb2 as pb
    from trimo_replay import SensorReplay, read_epoch, restamped

    replay = SensorReplay(args.recording, args.sensor, pb)
    out = sys.stdout.buffer

    def write(envelope):
        data = envelope.SerializeToString()
        out.write(struct.pack("<I", len(data)) + data)
        out.flush()

    # First the sensor's description: for depth frames, the intrinsics and
    # image size the server finds the wand with.
    hello = pb.Envelope()
    hello.handshake.client_name = "pipe-bridge-%d" % args.sensor
    hello.handshake.sensor.CopyFrom(replay.description)
    hello.handshake.sends_depth = True
    hello.handshake.detects_wand = False
    write(hello)

    epoch = args.epoch_ns
    while epoch is None and args.epoch_file:
        epoch = read_epoch(args.epoch_file)
        time.sleep(0.01)
    if epoch is None:
        epoch = time.monotonic_ns()
    sent = 0
    try:
        for t_scene, m in replay.frames:
            due = epoch + t_scene
            wait = due - time.monotonic_ns()
            if wait > 0:
                time.sleep(wait / 1e9)
            elif wait < -1_000_000_000:
                continue  # more than a second late: the moment is gone
            write(restamped(m, due, args.sensor))
            sent += 1
    except BrokenPipeError:
        # trimo's client ended (its server shut down): nothing to say.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    print("pipe bridge: wrote %d frames of sensor %d" % (sent, args.sensor),
          file=sys.stderr)


if __name__ == "__main__":
    main()
