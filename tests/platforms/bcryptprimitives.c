/* Test-only stand-in for Windows' bcryptprimitives.dll, which Wine 8.0 lacks: Rust's
 * standard library imports ProcessPrng from it (Windows 10 and later have the real
 * one). Placed beside the test harness under Wine; never shipped in an FMU.
 * ProcessPrng fills `data` with random bytes (here from RtlGenRandom, advapi32's
 * SystemFunction036) and returns TRUE. */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG n = length > 0x10000000 ? 0x10000000 : (ULONG)length;
        if (!SystemFunction036(data, n)) return FALSE;
        data += n;
        length -= n;
    }
    return TRUE;
}
