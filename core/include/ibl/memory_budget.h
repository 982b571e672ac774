// How many input pixels this machine can prefilter now: the pixel budget follows the memory a
// job needs and the memory there is, not a fixed count (issue 16).
//
// The library's own defaults stay fixed (kDefaultMaxPixels, limits.h), so a call means the
// same on every machine; the command-line tool and the C ABI's load defaults ask this instead,
// so a 16k map is refused with a clear message on a machine that cannot hold it (rather than
// the kernel's out-of-memory kill), and a 32k map is accepted where it fits.
#pragma once

#include <cstdint>
#include <string>

namespace ibl {

// Bytes a prefilter call holds per input texel, the check included: 2.44 GiB at 16384 x 8192
// (19.5 bytes a texel, 12 of them the float RGB map; measured by scripts/process_bench.py),
// rounded up.
constexpr double kPrefilterBytesPerTexel = 20.0;

// The memory a new allocation can get now, in bytes: the smaller of /proc/meminfo's
// MemAvailable and the room under this process's cgroup limit (v2 memory.max less
// memory.current, or v1 memory.limit_in_bytes less memory.usage_in_bytes), -1 when neither
// can be read (not Linux).
std::int64_t available_memory_bytes();

// The largest input, in pixels, whose prefiltering fits in `available_bytes` (as returned by
// available_memory_bytes(); < 0: unknown, then kDefaultMaxPixels), at least 2^20 (a 1448 x 724
// map: a machine that cannot hold that cannot run at all) and at most 2^32.
std::int64_t memory_pixel_budget(std::int64_t available_bytes);

// "about 2.6 GiB": a byte count for messages.
std::string gib_text(double bytes);

}  // namespace ibl
