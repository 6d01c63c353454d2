"""Hostile inputs built by the tests themselves, small on disk however much they declare, and
a child process to try them in under an address-space limit (as the fuzz targets treat more
than 1 GiB as a finding)."""

import json
import struct
import subprocess
import sys
import textwrap
import zlib

_EXR_MAGIC = b"\x76\x2f\x31\x01"
_HALF, _FLOAT = 1, 2
_ZIP, _ZIP_LINES = 3, 16


def _attribute(name: str, kind: str, value: bytes) -> bytes:
    return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(value)) + value


def _header(width: int, height: int, channels: list[str], pixel_type: int, part: str | None) -> bytes:
    chlist = b"".join(c.encode() + b"\0" + struct.pack("<iB3xii", pixel_type, 0, 1, 1) for c in sorted(channels))
    window = struct.pack("<iiii", 0, 0, width - 1, height - 1)
    attributes = [
        _attribute("channels", "chlist", chlist + b"\0"),
        _attribute("compression", "compression", bytes([_ZIP])),
        _attribute("dataWindow", "box2i", window),
        _attribute("displayWindow", "box2i", window),
        _attribute("lineOrder", "lineOrder", b"\0"),
        _attribute("pixelAspectRatio", "float", struct.pack("<f", 1.0)),
        _attribute("screenWindowCenter", "v2f", struct.pack("<ff", 0.0, 0.0)),
        _attribute("screenWindowWidth", "float", struct.pack("<f", 1.0)),
    ]
    if part is not None:
        chunks = -(-height // _ZIP_LINES)
        attributes += [
            _attribute("name", "string", part.encode()),
            _attribute("type", "string", b"scanlineimage"),
            _attribute("chunkCount", "int", struct.pack("<i", chunks)),
        ]
    return b"".join(attributes) + b"\0"


def _zip_block_of_zeros(raw_bytes: int) -> bytes:
    # OpenEXR's ZIP: bytes interleaved, then each stored as its difference from the previous
    # plus 128, then deflated. Zeros interleave to zeros and difference to 128 after the first.
    return zlib.compress(b"\0" + b"\x80" * (raw_bytes - 1), 9)


def exr_of_zeros(path, width: int, height: int, channels: list[str], parts: int = 1, pixel_type: int = _FLOAT):
    """A scanline OpenEXR file of `parts` parts, each `width`×`height` zeros in `channels`,
    ZIP-compressed: a 16384² float channel is a 1 MB file that decodes to 1 GiB."""
    sample_bytes = 4 if pixel_type == _FLOAT else 2
    chunks = -(-height // _ZIP_LINES)
    full_block = _zip_block_of_zeros(_ZIP_LINES * width * len(channels) * sample_bytes)
    last_lines = height - (chunks - 1) * _ZIP_LINES
    last_block = _zip_block_of_zeros(last_lines * width * len(channels) * sample_bytes)
    multi = parts > 1
    version = struct.pack("<i", 2 | (0x1000 if multi else 0))
    headers = b"".join(_header(width, height, channels, pixel_type, f"part{p}" if multi else None) for p in range(parts))
    if multi:
        headers += b"\0"
    start = len(_EXR_MAGIC) + len(version) + len(headers) + 8 * chunks * parts
    tables, blocks, at = [], [], start
    for p in range(parts):
        offsets = []
        for c in range(chunks):
            data = full_block if c < chunks - 1 else last_block
            chunk = (struct.pack("<i", p) if multi else b"") + struct.pack("<ii", c * _ZIP_LINES, len(data)) + data
            offsets.append(at)
            blocks.append(chunk)
            at += len(chunk)
        tables.append(struct.pack(f"<{chunks}Q", *offsets))
    with open(path, "wb") as f:
        f.write(_EXR_MAGIC + version + headers + b"".join(tables))
        f.writelines(blocks)
    return path


def hdr_with_exponent_255(path, width: int = 8, height: int = 4):
    """A Radiance HDR whose every texel has the RGBE exponent 255: values near 1.7e38, which
    decode to the half-float clamp (65504) over the whole image."""
    header = f"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {height} +X {width}\n".encode()
    with open(path, "wb") as f:
        f.write(header + bytes([200, 200, 200, 255]) * (width * height))
    return path


def run_limited(code: str, address_space_gib: float, timeout: float = 120.0) -> subprocess.CompletedProcess:
    """Runs `code` in a fresh Python (this one's, so matcap_native imports) with its address
    space limited, and returns the finished process; its last line of stdout is the JSON the
    code printed."""
    limit = int(address_space_gib * (1 << 30))
    prelude = textwrap.dedent(f"""
        import resource
        resource.setrlimit(resource.RLIMIT_AS, ({limit}, {limit}))
        import json, matcap_native, numpy as np
    """)
    return subprocess.run([sys.executable, "-c", prelude + textwrap.dedent(code)], capture_output=True, text=True,
                          timeout=timeout)


def outcome(done: subprocess.CompletedProcess) -> dict:
    """What the child printed last as JSON, or what killed it."""
    lines = done.stdout.strip().splitlines()
    if done.returncode or not lines:
        return {"died": done.returncode, "stderr": done.stderr[-2000:]}
    return json.loads(lines[-1])


# The child's way of saying what a call did: {"error": class name, "message": str} or {"ok": ...}.
TRY = """
def attempt(call):
    try:
        value = call()
    except Exception as e:
        print(json.dumps({"error": type(e).__name__, "message": str(e)[:2000]}))
    else:
        print(json.dumps({"ok": repr(value)[:200]}))
"""
