#include "ffmpeg_library.hpp"

#include <dlfcn.h>

extern "C" {
#include <libavcodec/version.h>
#include <libavformat/version.h>
#include <libavutil/version.h>
}

#include "recal/core/error.hpp"

namespace recal::io_detail {
namespace {

[[noreturn]] void missing(const std::string& recording, const std::string& what) {
  throw Error(recording,
              "reading Azure Kinect recordings needs FFmpeg's libavformat (Debian package libavformat" +
                  std::to_string(LIBAVFORMAT_VERSION_MAJOR) + "): " + what,
              ErrorKind::kRuntime);
}

/// One FFmpeg library by the soname of the headers recal was compiled against (another major version has another
/// ABI). Never closed: the importer's log callback stays installed in libavutil for the life of the process.
struct SharedLibrary {
  SharedLibrary(const char* name, int major_version, const std::string& recording)
      : soname(std::string(name) + ".so." + std::to_string(major_version)), recording_(recording) {
    handle_ = dlopen(soname.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle_) {
      const char* reason = dlerror();
      missing(recording_, reason ? reason : "cannot load " + soname);
    }
  }

  template <typename Function>
  void resolve(Function& function, const char* symbol) const {
    dlerror();  // clears an earlier message: a null address is an error only when dlerror reports one
    void* address = dlsym(handle_, symbol);
    if (const char* reason = dlerror()) missing(recording_, reason);
    if (!address) missing(recording_, soname + " has no function " + symbol);
    function = reinterpret_cast<Function>(address);
  }

  std::string soname;

 private:
  void* handle_ = nullptr;
  const std::string& recording_;
};

FfmpegLibrary load(const std::string& recording) {
  // libavformat first: it brings the libavcodec and libavutil it was built with, which the next two then name.
  const SharedLibrary avformat("libavformat", LIBAVFORMAT_VERSION_MAJOR, recording);
  const SharedLibrary avcodec("libavcodec", LIBAVCODEC_VERSION_MAJOR, recording);
  const SharedLibrary avutil("libavutil", LIBAVUTIL_VERSION_MAJOR, recording);
  FfmpegLibrary f{};
// The member and the symbol share the name, so they cannot drift apart.
#define RECAL_RESOLVE(library, function) library.resolve(f.function, #function)
  RECAL_RESOLVE(avformat, avformat_open_input);
  RECAL_RESOLVE(avformat, avformat_close_input);
  RECAL_RESOLVE(avformat, av_read_frame);
  RECAL_RESOLVE(avcodec, av_packet_alloc);
  RECAL_RESOLVE(avcodec, av_packet_free);
  RECAL_RESOLVE(avcodec, av_packet_unref);
  RECAL_RESOLVE(avutil, av_dict_get);
  RECAL_RESOLVE(avutil, av_strerror);
  RECAL_RESOLVE(avutil, av_log_set_callback);
  RECAL_RESOLVE(avutil, av_log_format_line2);
#undef RECAL_RESOLVE
  return f;
}

}  // namespace

const FfmpegLibrary& ffmpeg_library(const std::string& recording) {
  // A static whose initialisation throws is initialised again by the next call ([stmt.dcl]): a later import
  // retries, and its error names its own recording.
  static const FfmpegLibrary library = load(recording);
  return library;
}

}  // namespace recal::io_detail
