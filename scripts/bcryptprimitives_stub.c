/* A stand-in for Windows' bcryptprimitives.dll with its one function that Rust's standard
 * library imports, ProcessPrng (random bytes, e.g. for HashMap seeds). Wine 8 has no such DLL,
 * so without it TankSlosh.dll does not load there; scripts/win64_check.sh builds this stub
 * beside its test master. Real Windows (10 and later) has the DLL: it is not shipped in the FMU.
 * The bytes come from RtlGenRandom (advapi32's SystemFunction036), which Wine provides. */
#include <windows.h>

BOOLEAN NTAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG chunk = length > 0x40000000 ? 0x40000000 : (ULONG)length;
        if (!SystemFunction036(data, chunk)) return FALSE;
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}
