"""The FMU's two binaries, read from the archive as an importer gets them (README "Platforms"):

- binaries/linux64/TankSlosh.so and binaries/win64/TankSlosh.dll are both there;
- the DLL exports exactly the 34 FMI 2.0 co-simulation functions, the same names as the .so,
  and imports only DLLs that Windows has (no MinGW runtime DLL);
- the glibc the .so needs, measured from its dynamic symbols (`objdump -T`: the newest GLIBC_
  version it references), is the one README.md and the FMU's documentation page state.

The run of the DLL under wine64 is scripts/win64_check.sh (a stage of scripts/test.sh).
"""

import re
import struct
import subprocess
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SO = "binaries/linux64/TankSlosh.so"
DLL = "binaries/win64/TankSlosh.dll"
# DLLs a Windows 10+ installation has; the MinGW runtime (libgcc_s_seh-1.dll,
# libwinpthread-1.dll, libstdc++-6.dll) is not among them
SYSTEM_DLLS = {"kernel32.dll", "ntdll.dll", "msvcrt.dll", "userenv.dll", "ws2_32.dll",
               "bcryptprimitives.dll", "advapi32.dll", "bcrypt.dll", "api-ms-win-core-synch-l1-2-0.dll"}


@pytest.fixture(scope="module")
def binaries(fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        names = set(z.namelist())
        return {name: z.read(name) for name in (SO, DLL) if name in names}


class PortableExecutable:
    """The export names and imported DLL names of a PE32+ image (Microsoft PE format:
    DOS header -> PE signature -> COFF header -> optional header with the data directories
    -> section table, to map relative virtual addresses to file offsets)."""

    def __init__(self, data: bytes):
        self.data = data
        pe = struct.unpack_from("<I", data, 0x3C)[0]
        assert data[:2] == b"MZ" and data[pe:pe + 4] == b"PE\0\0", "not a PE image"
        machine, n_sections = struct.unpack_from("<HH", data, pe + 4)
        self.machine = machine
        optional_size = struct.unpack_from("<H", data, pe + 20)[0]
        optional = pe + 24
        self.magic = struct.unpack_from("<H", data, optional)[0]
        assert self.magic == 0x20B, "not PE32+ (64-bit)"
        directories = optional + 112  # PE32+: data directories follow 112 bytes of fields
        self.directory = [struct.unpack_from("<II", data, directories + 8 * i) for i in range(2)]
        self.sections = []
        for i in range(n_sections):
            at = optional + optional_size + 40 * i
            vsize, va, raw_size, raw = struct.unpack_from("<IIII", data, at + 8)
            self.sections.append((va, max(vsize, raw_size), raw))

    def offset(self, rva: int) -> int:
        for va, size, raw in self.sections:
            if va <= rva < va + size:
                return rva - va + raw
        raise ValueError(f"RVA {rva:#x} is in no section")

    def string(self, rva: int) -> str:
        at = self.offset(rva)
        return self.data[at:self.data.index(b"\0", at)].decode("ascii")

    def exports(self):
        rva, _ = self.directory[0]
        n_names, _, names = struct.unpack_from("<III", self.data, self.offset(rva) + 24)
        return [self.string(struct.unpack_from("<I", self.data, self.offset(names) + 4 * i)[0])
                for i in range(n_names)]

    def imports(self):
        rva, _ = self.directory[1]
        at, dlls = self.offset(rva), []
        while True:  # import directory entries of 20 bytes, closed by a zero entry
            entry = struct.unpack_from("<IIIII", self.data, at)
            if not any(entry):
                return dlls
            dlls.append(self.string(entry[3]))
            at += 20


def so_dynamic_symbols(path: Path):
    """(name, version) of each dynamic symbol of the .so, from `objdump -T`."""
    out = subprocess.run(["objdump", "-T", str(path)], check=True, capture_output=True,
                         text=True).stdout
    symbols = []
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2 and re.match(r"^[0-9a-f]{16}$", parts[0]):
            version = next((p.strip("()") for p in parts if p.strip("()").startswith("GLIBC_")), None)
            symbols.append((parts[-1], version))
    return symbols


@pytest.fixture(scope="module")
def so_symbols(binaries, tmp_path_factory):
    path = tmp_path_factory.mktemp("so") / "TankSlosh.so"
    path.write_bytes(binaries[SO])
    return so_dynamic_symbols(path)


def glibc_required(symbols):
    versions = {tuple(int(x) for x in v[len("GLIBC_"):].split("."))
                for _, v in symbols if v and re.match(r"^GLIBC_[0-9.]+$", v)}
    return ".".join(map(str, max(versions)))


def test_both_platforms_are_in_the_fmu(binaries):
    assert SO in binaries and DLL in binaries, f"the FMU holds {sorted(binaries)}"


def test_dll_exports_exactly_the_fmi_functions(binaries, so_symbols):
    pe = PortableExecutable(binaries[DLL])
    assert pe.machine == 0x8664, "not an x86-64 image"
    exports = pe.exports()
    fmi_in_so = {name for name, _ in so_symbols if name.startswith("fmi2")}
    assert len(exports) == 34, f"{len(exports)} exports: {exports}"
    assert set(exports) == fmi_in_so, "the DLL and the .so export different FMI functions"


def test_dll_imports_only_windows_dlls(binaries):
    imports = {name.lower() for name in PortableExecutable(binaries[DLL]).imports()}
    assert imports and imports <= SYSTEM_DLLS, f"unexpected DLLs: {sorted(imports - SYSTEM_DLLS)}"


def test_documented_glibc_is_the_measured_one(binaries, so_symbols, fmu_path):
    version = glibc_required(so_symbols)
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    stated = set(re.findall(r"glibc (\d+\.\d+)", readme))
    assert stated == {version}, f"README.md states glibc {sorted(stated)}; the .so needs {version}"
    with zipfile.ZipFile(fmu_path) as z:
        page = z.read("documentation/index.html").decode("utf-8")
    assert f"GLIBC_{version} is the newest it references" in page
