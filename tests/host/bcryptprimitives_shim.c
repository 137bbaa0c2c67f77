/* Test-only stand-in for Windows' bcryptprimitives.dll, which wine 8.0 does not have.
 *
 * Rust's standard library on Windows imports ProcessPrng from bcryptprimitives.dll (every
 * Windows 10 and later has it). Under Debian's wine 8.0 the DLL is missing, so the FMU
 * library would not load at all. The tests put this shim next to the host executable;
 * it forwards to RtlGenRandom (advapi32's SystemFunction036), which wine does provide.
 * The shipped FMU DLL is not changed: on real Windows the system's DLL is used.
 */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG chunk = length > 0x7fffffff ? 0x7fffffff : (ULONG)length;
        if (!SystemFunction036(data, chunk)) return FALSE;
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}
