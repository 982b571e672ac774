#include "exr_file.h"

#include <unistd.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfPartType.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <ImfThreading.h>
#include <Iex.h>
#include <half.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <memory>
#include <mutex>
#include <new>
#include <thread>
#include <vector>

#include "ibl/atomic_file.h"
#include "ibl/convention.h"
#include "ibl/error.h"

namespace ibl {

namespace {

std::string quoted(const std::string& path) { return "'" + path + "'"; }

// One line of OpenEXR's message (some hold newlines).
std::string one_line(const char* what) {
  std::string msg = what ? what : "";
  while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
  for (std::size_t i = msg.find('\n'); i != std::string::npos; i = msg.find('\n', i)) msg.replace(i, 1, "; ");
  return msg.empty() ? "no detail given by OpenEXR" : msg;
}

const char* pixel_type_name(Imf::PixelType t) {
  switch (t) {
    case Imf::HALF: return "half";
    case Imf::FLOAT: return "float";
    case Imf::UINT: return "uint";
    default: return "unknown";
  }
}

std::string lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

// Which of the file's channels become R, G, B (or the one grey channel), in OpenImageIO's
// order (exr_file.h): names split at their last '.' into a layer and a suffix; layers in
// name order, the unnamed one first; within a layer R, G, B, then A (or "alpha"), then the
// rest by name, the suffixes matched without case. The first A is alpha and is skipped.
// So "diffuse.R/G/B" is R, G, B (not the alphabetical B, G, R) and Blender's
// "ViewLayer.Combined.R/G/B/A" drops its A.
std::vector<std::string> colour_channels(const Imf::ChannelList& channels) {
  struct Named {
    std::string layer, suffix, name;
    int rank;  // 0-2 R, G, B; 3 alpha; 4 anything else
  };
  std::vector<Named> all;
  for (auto it = channels.begin(); it != channels.end(); ++it) {
    const std::string name = it.name();
    const std::size_t dot = name.rfind('.');
    Named n{dot == std::string::npos ? "" : name.substr(0, dot),
            dot == std::string::npos ? name : name.substr(dot + 1), name, 4};
    const std::string l = lower(n.suffix);
    n.rank = l == "r" ? 0 : l == "g" ? 1 : l == "b" ? 2 : (l == "a" || l == "alpha") ? 3 : 4;
    all.push_back(std::move(n));
  }
  std::stable_sort(all.begin(), all.end(), [](const Named& a, const Named& b) {
    if (a.layer != b.layer) return a.layer < b.layer;
    if (a.rank != b.rank) return a.rank < b.rank;
    return a.suffix < b.suffix;
  });
  std::vector<std::string> colour;
  bool alpha_seen = false;
  for (const Named& n : all) {
    if (n.rank == 3 && !alpha_seen) {
      alpha_seen = true;
      continue;
    }
    colour.push_back(n.name);
  }
  if (colour.empty() && !all.empty()) colour.push_back(all.front().name);  // a lone alpha, as grey
  colour.resize(colour.size() >= 3 ? 3 : std::min<std::size_t>(colour.size(), 1));
  return colour;
}

// An OpenEXR output stream over an AtomicFile's descriptor: OpenEXR seeks back to write the
// line offset table, so each write is a pwrite(2) at the stream's position, checked in full
// (a full disk is an error here, not a short file).
class FdOStream : public Imf::OStream {
 public:
  FdOStream(int fd, const std::string& name) : Imf::OStream(name.c_str()), fd_(fd) {}
  void write(const char c[], int n) override {
    std::size_t done = 0;
    while (done < static_cast<std::size_t>(n)) {
      const ssize_t w = ::pwrite(fd_, c + done, static_cast<std::size_t>(n) - done,
                                 static_cast<off_t>(pos_ + done));
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) {
        failure_ = w < 0 ? std::strerror(errno) : "no byte written";
        throw Iex::IoExc(failure_);
      }
      done += static_cast<std::size_t>(w);
    }
    pos_ += static_cast<std::uint64_t>(n);
  }
  std::uint64_t tellp() override { return pos_; }
  void seekp(std::uint64_t pos) override { pos_ = pos; }
  const std::string& failure() const { return failure_; }

 private:
  int fd_;
  std::uint64_t pos_ = 0;
  std::string failure_;
};

// OpenEXR compresses and decompresses line blocks on its global thread pool, which starts
// with no threads. OpenImageIO, which read and wrote EXR before, gave it one per core (its
// "exr_threads" 0); so do we, once, unless the host chose a count already (the fuzzers set 1).
void use_cores() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (Imf::globalThreadCount() == 0) {
      Imf::setGlobalThreadCount(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    }
  });
}

// write_exr's body, which may throw std::bad_alloc (the half copy, OpenEXR's line buffers).
void write_exr_unchecked(AtomicFile& file, const EnvMap& map, bool half, const std::string& layout);

}  // namespace

EnvMap read_exr(const std::string& path, const LoadOptions& options, LoadReport& report, int* used) {
  use_cores();
  std::unique_ptr<Imf::InputFile> in;
  try {
    in = std::make_unique<Imf::InputFile>(path.c_str());
  } catch (const std::bad_alloc&) {
    throw Error(ErrorCode::kTooLarge, quoted(path) + ": the reader could not allocate its buffers "
                                                     "(a header that claims more than the file holds?)");
  } catch (const std::exception& e) {
    throw Error(ErrorCode::kNotAnImage, quoted(path) + ": not a readable image (a damaged OpenEXR file: " +
                                            one_line(e.what()) + ")");
  }
  const Imf::Header& header = in->header();
  if (header.hasType() && (header.type() == Imf::DEEPSCANLINE || header.type() == Imf::DEEPTILE)) {
    throw Error(ErrorCode::kNotAnImage, quoted(path) + ": deep images are not supported");
  }
  const Imath::Box2i dw = header.dataWindow();
  // In 64 bits: a hostile window's corners can be INT_MIN and INT_MAX.
  const std::int64_t width = std::int64_t{dw.max.x} - dw.min.x + 1;
  const std::int64_t height = std::int64_t{dw.max.y} - dw.min.y + 1;
  const Imf::ChannelList& channels = header.channels();
  int nchannels = 0;
  for (auto it = channels.begin(); it != channels.end(); ++it) ++nchannels;
  report.format = "openexr";
  report.source_channels = nchannels;
  if (nchannels == 0) {
    throw Error(ErrorCode::kBadSize, quoted(path) + ": image has zero size (" + std::to_string(width) +
                                         "x" + std::to_string(height) + ", 0 channels)");
  }
  check_envmap_size(path, width, height, options, &report.warnings);
  if (nchannels > 4) {
    report.warnings.push_back(quoted(path) + ": " + std::to_string(nchannels) +
                              " channels; using the first three as RGB");
  }
  const std::vector<std::string> colour = colour_channels(channels);
  report.pixel_type = pixel_type_name(channels.findChannel(colour.front())->type);
  // A subsampled colour channel (luminance-chroma files' RY, BY; any x/y sampling above 1)
  // has fewer samples than the map has texels; OpenImageIO refused these too.
  for (const std::string& name : colour) {
    const Imf::Channel* ch = channels.findChannel(name);
    if (ch->xSampling != 1 || ch->ySampling != 1) {
      throw Error(ErrorCode::kNotAnImage,
                  quoted(path) + ": channel '" + name + "' is subsampled (" + std::to_string(ch->xSampling) +
                      " x " + std::to_string(ch->ySampling) + "); subsampled colour channels are not supported");
    }
  }
  if (const auto* layout = header.findTypedAttribute<Imf::StringAttribute>("ibl:layout")) {
    report.layout = layout->value();
  }
  *used = static_cast<int>(colour.size());
  // OpenEXR reads the line blocks a short file lacks as zeros, without an error (an 893-byte
  // file declaring 117440528 x 1 "loaded" in 5.6 s); isComplete() says whether every block's
  // offset is in the file. Asked before allocating the map.
  if (!in->isComplete()) {
    throw Error(ErrorCode::kTruncated,
                quoted(path) + ": pixel data is truncated (the file ends before its last line block)");
  }
  // Nor does it notice an uncompressed block shorter than its lines (that same file's one
  // block): uncompressed pixels take exactly their bytes, so the file must be at least as long.
  if (header.compression() == Imf::NO_COMPRESSION) {
    std::uint64_t bytes = 0;
    for (auto it = channels.begin(); it != channels.end(); ++it) {
      const Imf::Channel& ch = it.channel();
      const std::uint64_t xs = static_cast<std::uint64_t>(std::max(1, ch.xSampling));
      const std::uint64_t ys = static_cast<std::uint64_t>(std::max(1, ch.ySampling));
      bytes += (static_cast<std::uint64_t>(width) / xs) * (static_cast<std::uint64_t>(height) / ys) *
               (ch.type == Imf::HALF ? 2u : 4u);
    }
    std::error_code ec;
    const std::uintmax_t file_size = std::filesystem::file_size(path, ec);
    if (!ec && file_size < bytes) {
      throw Error(ErrorCode::kTruncated,
                  quoted(path) + ": pixel data is truncated (its uncompressed pixels take " +
                      std::to_string(bytes) + " bytes; the file has " + std::to_string(file_size) + ")");
    }
  }

  EnvMap map;
  try {
    map = EnvMap(static_cast<int>(width), static_cast<int>(height), options.convention);
  } catch (const std::bad_alloc&) {
    throw Error(ErrorCode::kTooLarge, quoted(path) + ": not enough memory for " + std::to_string(width) +
                                          "x" + std::to_string(height) + " pixels");
  }
  // Every slice points into the map: RGB to its three floats, or grey to all three (the
  // same channel read into R, G and B, each slice its own offset).
  Imf::FrameBuffer fb;
  const std::size_t xs = 3 * sizeof(float);
  const std::size_t ys = xs * static_cast<std::size_t>(width);
  for (int k = 0; k < 3; ++k) {
    const std::string& name = colour[colour.size() == 3 ? k : 0];
    // A grey channel goes to three slices, which OpenEXR's frame buffer keys by name: read it
    // once into R and copy below.
    if (colour.size() == 1 && k > 0) break;
    fb.insert(name, Imf::Slice::Make(Imf::FLOAT, map.data() + k, dw, xs, ys));
  }
  try {
    in->setFrameBuffer(fb);
    in->readPixels(dw.min.y, dw.max.y);
  } catch (const std::bad_alloc&) {
    // OpenEXR allocates buffers of its own as the header says (see image_io.cpp's history: an
    // 893-byte file declaring 117440528 x 1 within a 2^28 budget).
    throw Error(ErrorCode::kTooLarge, quoted(path) + ": the reader could not allocate its buffers for " +
                                          std::to_string(width) + "x" + std::to_string(height) +
                                          " pixels (a header that claims more than the file holds?)");
  } catch (const std::exception& e) {
    throw Error(ErrorCode::kTruncated,
                quoted(path) + ": pixel data is truncated or corrupt (" + one_line(e.what()) + ")");
  }
  if (colour.size() == 1) {
    float* px = map.data();
    for (std::size_t i = 0; i < map.texel_count(); ++i) px[3 * i + 1] = px[3 * i + 2] = px[3 * i];
  }
  return map;
}

void write_exr(AtomicFile& file, const EnvMap& map, bool half, const std::string& layout) {
  try {
    write_exr_unchecked(file, map, half, layout);
  } catch (const std::bad_alloc&) {
    file.fail("not enough memory to write the map");
  }
}

namespace {

void write_exr_unchecked(AtomicFile& file, const EnvMap& map, bool half, const std::string& layout) {
  use_cores();
  const Imf::PixelType type = half ? Imf::HALF : Imf::FLOAT;
  Imf::Header header(map.width(), map.height());
  // PIZ (lossless wavelet + Huffman): on the prefiltered maps, rounded to fewer mantissa bits
  // (map_storage.h), 5x faster than zip at the same size (docs/storage.md).
  header.compression() = Imf::PIZ_COMPRESSION;
  for (const char* name : {"R", "G", "B"}) header.channels().insert(name, Imf::Channel(type));
  header.insert("oiio:ColorSpace", Imf::StringAttribute("Linear"));
  header.insert("ibl:convention", Imf::StringAttribute(convention_name(map.convention())));
  if (!layout.empty()) header.insert("ibl:layout", Imf::StringAttribute(layout));

  // OpenEXR's writer does not convert between the frame buffer's type and the file's, so a
  // half file is written from a half copy (round to nearest, Imath::half's conversion).
  std::vector<Imath::half> halves;
  if (half) halves.assign(map.data(), map.data() + 3 * map.texel_count());
  Imf::FrameBuffer fb;
  const std::size_t size = half ? sizeof(Imath::half) : sizeof(float);
  const std::size_t xs = 3 * size;
  const std::size_t ys = xs * static_cast<std::size_t>(map.width());
  // OpenEXR's slices take a non-const pointer even for writing; it only reads them here.
  char* base = half ? reinterpret_cast<char*>(halves.data())
                    : reinterpret_cast<char*>(const_cast<float*>(map.data()));
  const char* names[3] = {"R", "G", "B"};
  for (int k = 0; k < 3; ++k) fb.insert(names[k], Imf::Slice(type, base + k * size, xs, ys));
  // The stream is declared first so that it outlives the file, whose destructor may still
  // write the offset table while an error unwinds.
  FdOStream stream(file.fd(), file.temporary_path());
  try {
    Imf::OutputFile out(stream, header, Imf::globalThreadCount());
    out.setFrameBuffer(fb);
    out.writePixels(map.height());
  } catch (const std::exception& e) {
    file.fail("writing the OpenEXR file failed (" +
              (stream.failure().empty() ? one_line(e.what()) : stream.failure()) + ")");
  }
  if (!stream.failure().empty()) file.fail("writing failed (" + stream.failure() + ")");
  file.close_temporary();
}

}  // namespace

}  // namespace ibl
