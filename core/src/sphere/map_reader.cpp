#include "ibl/map_reader.h"

#include "ibl/error.h"

namespace ibl {

const char* reader_name(Reader r) { return r == Reader::kCubic ? "cubic" : "bilinear"; }

Reader parse_reader(const std::string& name) {
  if (name == "bilinear") return Reader::kBilinear;
  if (name == "cubic") return Reader::kCubic;
  throw Error(ErrorCode::kInvalidArgument, "unknown reader '" + name + "' (expected bilinear or cubic)");
}

MapReader::MapReader(const EnvMap& samples, Reader reader) : samples_(&samples), reader_(reader) {
  if (reader == Reader::kCubic) spline_ = BsplineMap(samples);
}

}  // namespace ibl
