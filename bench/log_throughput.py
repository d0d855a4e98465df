"""Session log throughput: 1,000 JPEG frames of 1280x720 through SessionWriter and SessionReader.

Writes the frames as ``sensor_msgs/msg/CompressedImage`` records (CDR encoding, zstd chunks and
the periodic flush thread included; once with the default settings, once with ``fsync=True``),
reads them back as typed records, and measures the mcap library's raw Writer on the same CDR
payloads in the same run as the baseline. "decode" means CDR bytes to a typed record; decoding
the JPEG pixels is perception's cost, not the log's. Medians over repeats, each write starting
from a synced page cache; every frame is a distinct photo-like JPEG (~115 KB) so that zstd cannot
shrink the data by matching repeated frames.
"""

from __future__ import annotations

import os
import random
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np
from mcap.reader import make_reader
from mcap.well_known import MessageEncoding, Profile, SchemaEncoding
from mcap.writer import CompressionType, Writer

from robotest.schema import SessionMetadata, SessionReader, SessionWriter, topics
from robotest.schema.messages import CompressedImage, encode, schema_text
from robotest.schema.writer import OFFERED_QOS_PROFILES

sys.path.insert(0, str(Path(__file__).parent))
from _common import emit

FRAMES = 1000
WIDTH, HEIGHT = 1280, 720
REPEATS = 5
T0 = 1_700_000_000_000_000_000
FRAME_PERIOD_NS = 33_000_000
TOPIC = topics.camera_image(topics.ROLE_DUT)


def photo_like_frames(count: int, seed: int = 0) -> list[bytes]:
    """Distinct JPEGs that look like a camera photo of a phone screen on a desk: soft lighting, a
    bright screen with list rows and text, blur and sensor noise, a slightly moving camera."""
    rng = np.random.default_rng(seed)
    margin = 64
    h, w = HEIGHT + margin, WIDTH + margin
    y, x = np.mgrid[0:h, 0:w].astype(np.float32)
    light = 90 + 40 * np.sin(x / 300) + 30 * np.cos(y / 200)
    canvas = np.dstack([light, light * 0.9 + 10, light * 0.8 + 20]).astype(np.uint8)
    cv2.rectangle(canvas, (430, 90), (910, 690), (232, 232, 236), -1)
    for row in range(8):
        top = 120 + row * 68
        cv2.rectangle(canvas, (460, top), (880, top + 50), (60 + row * 20, 120, 200 - row * 10), -1)
        cv2.putText(
            canvas, f"Settings item {row}", (480, top + 35), cv2.FONT_HERSHEY_SIMPLEX, 0.9, (20, 20, 20), 2
        )
    blurred = cv2.GaussianBlur(canvas, (5, 5), 1.2)
    noise = rng.normal(0, 3.0, (h, w, 3)).astype(np.int16)
    frames = []
    for i in range(count):
        dx, dy = int(rng.integers(0, margin)), int(rng.integers(0, margin))
        nx, ny = int(rng.integers(0, margin)), int(rng.integers(0, margin))
        view = blurred[dy : dy + HEIGHT, dx : dx + WIDTH].astype(np.int16)
        view += noise[ny : ny + HEIGHT, nx : nx + WIDTH]
        image = np.clip(view, 0, 255).astype(np.uint8)
        cv2.putText(image, f"frame {i}", (40, 60), cv2.FONT_HERSHEY_SIMPLEX, 1.2, (250, 250, 250), 2)
        ok, buf = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, 90])
        if not ok:
            raise RuntimeError("cv2.imencode failed")
        frames.append(buf.tobytes())
    return frames


def metadata() -> SessionMetadata:
    return SessionMetadata(
        rig="bench",
        devices={topics.ROLE_DUT: "bench"},
        app="bench",
        strategy="none",
        seed=0,
        clock="sim",
        started_ns=T0,
    )


def write_session(path: Path, records: list[CompressedImage], fsync: bool = False) -> float:
    start = time.perf_counter()
    with SessionWriter(path, metadata(), overwrite=True, fsync=fsync) as writer:
        for record in records:
            writer.write(TOPIC, record, record.stamp_ns)
    return time.perf_counter() - start


def write_raw(path: Path, payloads: list[bytes]) -> float:
    """The baseline: mcap's own Writer, same chunking and compression, payloads already CDR."""
    start = time.perf_counter()
    with path.open("wb") as stream:
        writer = Writer(stream, compression=CompressionType.ZSTD)
        writer.start(profile=Profile.ROS2)
        schema = writer.register_schema(
            CompressedImage.ros_type, SchemaEncoding.ROS2, schema_text(CompressedImage.ros_type).encode()
        )
        channel = writer.register_channel(
            TOPIC, MessageEncoding.CDR, schema, {"offered_qos_profiles": OFFERED_QOS_PROFILES}
        )
        for i, payload in enumerate(payloads):
            t = T0 + i * FRAME_PERIOD_NS
            writer.add_message(channel, t, payload, t)
        writer.finish()  # type: ignore[no-untyped-call]
    return time.perf_counter() - start


def read_session(path: Path) -> float:
    start = time.perf_counter()
    with SessionReader(path) as reader:
        count = sum(1 for entry in reader.messages() if isinstance(entry.record, CompressedImage))
    if count != FRAMES:
        raise RuntimeError(f"read {count} frames, wrote {FRAMES}")
    return time.perf_counter() - start


def read_raw(path: Path) -> float:
    start = time.perf_counter()
    with path.open("rb") as stream:
        count = sum(1 for _ in make_reader(stream).iter_messages())
    if count != FRAMES:
        raise RuntimeError(f"read {count} raw messages, wrote {FRAMES}")
    return time.perf_counter() - start


def median(values: list[float]) -> float:
    return sorted(values)[len(values) // 2]


def main() -> None:
    jpegs = photo_like_frames(FRAMES)
    records = [CompressedImage(T0 + i * FRAME_PERIOD_NS, "dut_camera", jpeg) for i, jpeg in enumerate(jpegs)]
    payloads = [encode(record) for record in records]
    with tempfile.TemporaryDirectory(prefix="robotest-bench-") as tmp:
        ours, raw = Path(tmp) / "session.mcap", Path(tmp) / "raw.mcap"
        # Interleave the two writers so that drifting machine load hits both alike.
        write_s, fsync_write_s, raw_write_s = [], [], []
        for _ in range(REPEATS):
            # os.sync first: no run pays for the write-back of the one before.
            os.sync()
            raw_write_s.append(write_raw(raw, payloads))
            os.sync()
            fsync_write_s.append(write_session(ours, records, fsync=True))
            os.sync()
            write_s.append(write_session(ours, records))
        read_s = [read_session(ours) for _ in range(REPEATS)]
        raw_read_s = [read_raw(ours) for _ in range(REPEATS)]
        file_mb = ours.stat().st_size / 1e6
        raw_file_mb = raw.stat().st_size / 1e6
        with SessionReader(ours) as reader:
            targets = [T0 + random.Random(1).randrange(FRAMES * FRAME_PERIOD_NS) for _ in range(50)]
            seek_s = []
            for t in targets:
                start = time.perf_counter()
                hit = reader.seek(t)
                seek_s.append(time.perf_counter() - start)
                if hit is None or hit.log_time_ns < t:
                    raise RuntimeError(f"seek to {t} found {hit}")
    write_mb_s = file_mb / median(write_s)
    raw_write_mb_s = raw_file_mb / median(raw_write_s)
    emit(
        {
            "benchmark": "log_throughput",
            "frames": FRAMES,
            "frame_kb_mean": round(sum(map(len, jpegs)) / FRAMES / 1e3, 1),
            "file_mb": round(file_mb, 1),
            "repeats": REPEATS,
            "write_mb_s": round(write_mb_s, 1),
            "write_frames_s": round(FRAMES / median(write_s), 1),
            "raw_writer_mb_s": round(raw_write_mb_s, 1),
            "write_vs_raw": round(write_mb_s / raw_write_mb_s, 3),
            "write_fsync_mb_s": round(file_mb / median(fsync_write_s), 1),
            "write_fsync_vs_raw": round(file_mb / median(fsync_write_s) / raw_write_mb_s, 3),
            "read_decode_frames_s": round(FRAMES / median(read_s), 1),
            "read_decode_mb_s": round(file_mb / median(read_s), 1),
            "raw_reader_frames_s": round(FRAMES / median(raw_read_s), 1),
            "read_vs_raw": round(median(raw_read_s) / median(read_s), 3),
            "seek_ms_median": round(median(seek_s) * 1e3, 3),
            "targets": {"write_mb_s": 150, "read_decode_frames_s": 3000, "write_vs_raw": 0.7},
        }
    )


if __name__ == "__main__":
    main()
