/* Included before every firmware source in a host build. memcpy is clipped to the size of
 * its destination object where the compiler knows it: a copy that runs past a local struct
 * lands on dead stack on the target and on live variables on the host (counted in stats). */
#ifndef SIL_PRELUDE_H
#define SIL_PRELUDE_H
#include <stddef.h>
#include <string.h>
void* sil_memcpy_clipped(void* dst, const void* src, size_t n, size_t dst_size);
#define memcpy(d, s, n) sil_memcpy_clipped((d), (s), (n), __builtin_object_size((d), 0))
#endif
