/* api.c - version, error names and the core count (shared by encoder and decoder). */
#define _POSIX_C_SOURCE 200809L
#include <unistd.h>

#include "sisr.h"

unsigned sisr_version_number(void) { return SISR_VERSION_NUMBER; }

int sisr_cores(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > 256 ? 256 : (int)n;
}
const char *sisr_version_string(void) { return SISR_VERSION_STRING; }

const char *sisr_error_name(int code)
{
    switch (code) {
    case SISR_OK: return "no error";
    case SISR_E_GENERIC: return "internal error";
    case SISR_E_IO: return "read or write error";
    case SISR_E_NOMEM: return "out of memory";
    case SISR_E_PARAM: return "invalid parameter";
    case SISR_E_BVH_SYNTAX: return "malformed BVH";
    case SISR_E_BVH_VALUE: return "invalid value in BVH motion data";
    case SISR_E_FORMAT: return "not a .sisr file";
    case SISR_E_UNSUPPORTED: return "unsupported .sisr version or feature";
    case SISR_E_CORRUPT: return "corrupt .sisr data";
    case SISR_E_TRUNCATED: return "truncated .sisr file (unexpected end of input)";
    case SISR_E_MEMLIMIT: return "memory limit exceeded";
    case SISR_E_LIMIT: return "input exceeds a limit";
    case SISR_E_INTERRUPTED: return "interrupted";
    case SISR_E_DICTIONARY: return "dictionary mismatch";
    default: return "unknown error";
    }
}
