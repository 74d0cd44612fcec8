"""Reads one sensor's frames out of a trimo recording, for the example
bridges to send as if a sensor captured them now: the body frames and
depth frames of a simulated sensor (`trimo simulate --depth-every N`), each
with the instant it was captured at in the simulated scene.

The recording layout (docs/formats.md): the 8 bytes "TRIMOREC", then
records, each a 4-byte little-endian payload length, the 4-byte CRC-32 of
the payload and the payload, a serialized trimo.wire.RecordEntry.
"""
import struct
import zlib

MAGIC = b"TRIMOREC"


def read_entries(path, pb):
    """Every intact RecordEntry of the recording at `path`."""
    with open(path, "rb") as f:
        if f.read(len(MAGIC)) != MAGIC:
            raise SystemExit("%s is not a trimo recording" % path)
        while True:
            head = f.read(8)
            if len(head) < 8:
                return
            length, crc = struct.unpack("<II", head)
            payload = f.read(length)
            if len(payload) < length or zlib.crc32(payload) != crc:
                raise SystemExit("%s: a damaged record" % path)
            entry = pb.RecordEntry()
            entry.ParseFromString(payload)
            yield entry


class SensorReplay:
    """One simulated sensor of a recording: its description, and its body
    and depth frames as (t_scene_ns, Envelope), in capture order. The
    scene's time is the simulator's true time: the client clock's stamps
    turned back with the sensor's recorded clock (offset and drift)."""

    def __init__(self, path, sensor_id, pb):
        self.description = pb.SensorDescription()
        self.frames = []
        truth = None
        for entry in read_entries(path, pb):
            if entry.WhichOneof("payload") == "sensor_truth" and \
                    entry.sensor_truth.sensor_id == sensor_id:
                truth = entry.sensor_truth
            if entry.WhichOneof("payload") != "message":
                continue
            m = entry.message
            kind = m.WhichOneof("kind")
            if kind == "body_frame" and m.body_frame.sensor_id == sensor_id:
                self.frames.append((m.body_frame.t_client_ns, m))
            elif kind == "depth_frame" and m.depth_frame.sensor_id == sensor_id:
                self.frames.append((m.depth_frame.t_client_ns, m))
        if truth is None:
            raise SystemExit("%s has no sensor %d" % (path, sensor_id))
        self.truth = truth
        d = self.description
        d.model = "replayed_kinect_v2"
        d.serial = "replay-%d" % sensor_id
        d.depth_intrinsics.CopyFrom(truth.intrinsics)
        d.depth_width = truth.depth_width
        d.depth_height = truth.depth_height
        d.frame_rate_hz = 30
        offset, drift = truth.clock_offset_ns, truth.clock_drift
        self.frames = sorted(
            ((int(round((t - offset) / (1 + drift))), m) for t, m in self.frames),
            key=lambda tm: tm[0])
        if not self.frames:
            raise SystemExit("%s has no frames of sensor %d" % (path, sensor_id))


def read_epoch(path):
    """The CLOCK_MONOTONIC instant (ns) written in the file at `path`, once
    it is there and whole; None before."""
    try:
        with open(path) as f:
            text = f.read()
    except FileNotFoundError:
        return None
    return int(text) if text.endswith("\n") else None


def restamped(envelope, t_ns, sensor_id):
    """A copy of a body or depth frame, stamped `t_ns` for `sensor_id`."""
    m = type(envelope)()
    m.CopyFrom(envelope)
    frame = m.body_frame if m.WhichOneof("kind") == "body_frame" else m.depth_frame
    frame.t_client_ns = t_ns
    frame.sensor_id = sensor_id
    if m.WhichOneof("kind") == "body_frame":
        m.body_frame.ClearField("simulated_truth")
    return m
