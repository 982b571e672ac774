// A walk over an OpenEXR file's header before OpenEXR reads it, so that a header cannot make
// it allocate without bound.
//
// Why: OpenEXR reads each header attribute's value into memory of the size the file declares
// (Imf::TypedAttribute<std::string>::readValueFrom), before anything checks that the file
// holds that many bytes. Found by fuzzing: a 30-byte file declaring a 2 GB string attribute
// made `ibl info` take 2.1 GB and 6-10 s; the pixel budget does not cover headers.
//
// So each attribute (name, type, int32 size; OpenEXR file layout, "Header" and "Attribute
// layout") is checked to fit in what is left of the file, part after part for a multi-part
// file, without reading the values, and the data window is held to the pixel budget (OpenEXR
// allocates line buffers for it on open). A file that passes goes to OpenEXR as it is.
#pragma once

#include <cstdint>
#include <string>

namespace ibl {

// Throws Error(kNotAnImage) naming the file if an attribute's declared size is negative or
// larger than the rest of the file, or a name or type runs past 255 bytes or the file's end;
// Error(kTooLarge) if a part's data window holds more than `max_pixels` pixels.
void precheck_exr_header(const std::string& path, std::int64_t max_pixels);

}  // namespace ibl
