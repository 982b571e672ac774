// libibl_oiio.so: OpenImageIO's readers and writers behind the C table of oiio_module.h. Built
// as its own module and never linked into the core; nothing here throws past the table.
#include "oiio_module.h"

#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <string>

#include "fd_write_proxy.h"

namespace {

void put(char* err, std::size_t size, const std::string& msg) {
  if (!err || size == 0) return;
  std::snprintf(err, size, "%s", msg.c_str());
}

void copy_field(char* dst, std::size_t size, const std::string& s) { std::snprintf(dst, size, "%s", s.c_str()); }

// OpenImageIO keeps errors per thread and per object; take them and clear both, on one line
// (it joins several errors with newlines).
std::string oiio_error(const std::string& own) {
  std::string msg = own;
  const std::string global = OIIO::geterror();
  if (msg.empty()) msg = global;
  while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
  for (std::size_t i = msg.find('\n'); i != std::string::npos; i = msg.find('\n', i)) msg.replace(i, 1, "; ");
  return msg.empty() ? "no detail given by OpenImageIO" : msg;
}

bool is_integer_type(const OIIO::TypeDesc& t) {
  return t.basetype != OIIO::TypeDesc::FLOAT && t.basetype != OIIO::TypeDesc::HALF &&
         t.basetype != OIIO::TypeDesc::DOUBLE;
}

void* open_image(const char* path, const char* reader, IblOiioInfo* info, char* err, std::size_t err_size) {
  try {
    // PNG and TIFF store colour unassociated from alpha; by default OpenImageIO multiplies it
    // by alpha on reading, which would darken (or blacken, where alpha is 0) the colour the
    // loader keeps after dropping alpha. Ask for the colour as stored.
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    // create() by format name makes that one reader, with no fallback to the others (some
    // crawl: the DICOM reader read a megabyte of zeros at 2 MB/s).
    auto in = OIIO::ImageInput::create(reader);
    OIIO::ImageSpec spec;
    if (!in || !in->open(path, spec, config)) {
      put(err, err_size, oiio_error(in ? in->geterror() : std::string()));
      return nullptr;
    }
    const OIIO::ImageSpec& s = in->spec();
    info->width = s.width;
    info->height = s.height;
    info->depth = s.depth;
    info->deep = s.deep ? 1 : 0;
    info->nchannels = s.nchannels;
    info->alpha_channel = s.alpha_channel;
    info->integer_type = is_integer_type(s.format) ? 1 : 0;
    copy_field(info->format, sizeof info->format, in->format_name());
    copy_field(info->pixel_type, sizeof info->pixel_type, s.format.c_str());
    copy_field(info->colorspace, sizeof info->colorspace, s.get_string_attribute("oiio:ColorSpace"));
    return in.release();
  } catch (const std::exception& e) {
    put(err, err_size, e.what());
    return nullptr;
  }
}

int read_image(void* handle, int chbegin, int chend, float* dest, char* err, std::size_t err_size) {
  auto* in = static_cast<OIIO::ImageInput*>(handle);
  try {
    const bool ok = in->read_image(0, 0, chbegin, chend, OIIO::TypeDesc::FLOAT, dest);
    // Some readers report a short read only as an error message after a "successful" read.
    if (!ok || in->has_error()) {
      put(err, err_size, oiio_error(in->geterror()));
      return kIblOiioFailed;
    }
    in->close();
    return kIblOiioOk;
  } catch (const std::bad_alloc&) {
    put(err, err_size, "the reader could not allocate its buffers");
    return kIblOiioNoMemory;
  } catch (const std::exception& e) {
    put(err, err_size, e.what());
    return kIblOiioFailed;
  }
}

void close_image(void* handle) { delete static_cast<OIIO::ImageInput*>(handle); }

int write_image(int fd, const char* temporary_path, const char* format_path, int width, int height,
                int nchannels, const float* pixels, const char* colorspace, char* err, std::size_t err_size) {
  try {
    // The proxy is declared first so it outlives the writer: when a write fails, the writer is
    // destroyed during unwinding and may still ask the stream for its position.
    ibl::FdWriteProxy proxy(fd, temporary_path);
    auto out = OIIO::ImageOutput::create(format_path);
    if (!out) {
      put(err, err_size, "no writer for this format (" + oiio_error("") + ")");
      return kIblOiioFailed;
    }
    auto fail = [&](const std::string& what) {
      std::string detail = proxy.failure();
      if (detail.empty()) detail = oiio_error(out->geterror());
      put(err, err_size, what + " (" + detail + ")");
      return kIblOiioFailed;
    };
    OIIO::ImageSpec spec(width, height, nchannels, OIIO::TypeDesc::FLOAT);
    spec.attribute("oiio:ColorSpace", colorspace);
    if (!out->supports("ioproxy") || !out->set_ioproxy(&proxy)) return fail("the writer cannot write checked");
    if (!out->open(temporary_path, spec)) return fail("cannot create the file");
    if (!out->write_image(OIIO::TypeDesc::FLOAT, pixels)) return fail("writing pixels failed");
    if (!out->close()) return fail("finishing the file failed");
    if (!proxy.failure().empty()) return fail("writing failed");
    return kIblOiioOk;
  } catch (const std::exception& e) {
    put(err, err_size, e.what());
    return kIblOiioFailed;
  }
}

const IblOiioApi kApi = {kIblOiioApiVersion, open_image, read_image, close_image, write_image};

}  // namespace

extern "C" __attribute__((visibility("default"))) const IblOiioApi* ibl_oiio_api(void) { return &kApi; }
