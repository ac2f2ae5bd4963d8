#!/usr/bin/python3
"""extract_vmlinux.py BZIMAGE OUT: writes the uncompressed kernel ELF inside a bzImage to OUT.

Why: under TCG the kernel's own decompressor takes ~2.5 s of emulated CPU time at every boot. qemu boots an
uncompressed vmlinux directly through its PVH entry point (the kernel needs CONFIG_PVH, Debian's has it), so the
vcan VM decompresses once on the host and caches the result. Exits 1 (and writes nothing) when the image has no
payload this understands or the payload cannot be PVH-booted; the caller then boots the bzImage as it is.
"""
import gzip
import lzma
import os
import struct
import subprocess
import sys

XEN_ELFNOTE_PHYS32_ENTRY = 18  # the note qemu looks for to PVH-boot an ELF kernel


def candidates(blob):
    """Yields (offset, decompress) for each compressed stream start found in the bzImage."""
    for magic, fn in ((b"\xfd7zXZ\x00", "xz"), (b"\x28\xb5\x2f\xfd", "zstd"), (b"\x1f\x8b\x08", "gzip")):
        start = 0
        while (off := blob.find(magic, start)) >= 0:
            yield off, fn
            start = off + 1


def decompress(data, kind):
    if kind == "xz":
        return lzma.LZMADecompressor().decompress(data)  # stops at the end of the stream, ignores the rest
    if kind == "gzip":
        return gzip.GzipFile(fileobj=__import__("io").BytesIO(data)).read1(1 << 30)
    return subprocess.run(["zstd", "-dc"], input=data, capture_output=True, check=False).stdout


def has_pvh_note(elf):
    if elf[:4] != b"\x7fELF" or elf[4] != 2:  # 64-bit ELF only
        return False
    e_phoff, = struct.unpack_from("<Q", elf, 0x20)
    e_phentsize, e_phnum = struct.unpack_from("<HH", elf, 0x36)
    for i in range(e_phnum):
        p_type, _, p_offset, _, _, p_filesz = struct.unpack_from("<IIQQQQ", elf, e_phoff + i * e_phentsize)
        if p_type != 4:  # PT_NOTE
            continue
        pos, end = p_offset, p_offset + p_filesz
        while pos + 12 <= end:
            namesz, descsz, ntype = struct.unpack_from("<III", elf, pos)
            name = elf[pos + 12:pos + 12 + namesz]
            if name.rstrip(b"\0") == b"Xen" and ntype == XEN_ELFNOTE_PHYS32_ENTRY:
                return True
            pos += 12 + (namesz + 3) // 4 * 4 + (descsz + 3) // 4 * 4
    return False


def main():
    src, out = sys.argv[1], sys.argv[2]
    with open(src, "rb") as f:
        blob = f.read()
    for off, kind in candidates(blob):
        try:
            elf = decompress(blob[off:], kind)
        except (lzma.LZMAError, OSError, EOFError):
            continue
        if has_pvh_note(elf):
            tmp = out + ".tmp%d" % os.getpid()
            with open(tmp, "wb") as f:
                f.write(elf)
            os.replace(tmp, out)  # atomic for concurrent runs
            return 0
    return 1


if __name__ == "__main__":
    sys.exit(main())
