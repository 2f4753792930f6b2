#pragma once
// The FFmpeg functions the Azure Kinect importer uses, loaded on demand (internal to recal_io).
//
// recal links no FFmpeg library: only reading an Azure Kinect .mkv needs one, and libavformat brings over a hundred
// shared libraries that every process linking recal_io would otherwise load at start. The importer is
// compiled against FFmpeg's headers and calls through this table, filled with dlopen/dlsym from the sonames of
// those headers (libavformat.so.<LIBAVFORMAT_VERSION_MAJOR>, likewise libavcodec and libavutil) on first use.

extern "C" {
#include <libavcodec/packet.h>
#include <libavformat/avformat.h>
#include <libavutil/dict.h>
#include <libavutil/error.h>
#include <libavutil/log.h>
}

#include <string>

namespace recal::io_detail {

/// Each member has the type of the FFmpeg function of the same name in the headers recal was built with.
struct FfmpegLibrary {
  // libavformat
  decltype(&::avformat_open_input) avformat_open_input;
  decltype(&::avformat_close_input) avformat_close_input;
  decltype(&::av_read_frame) av_read_frame;
  // libavcodec
  decltype(&::av_packet_alloc) av_packet_alloc;
  decltype(&::av_packet_free) av_packet_free;
  decltype(&::av_packet_unref) av_packet_unref;
  // libavutil
  decltype(&::av_dict_get) av_dict_get;
  decltype(&::av_strerror) av_strerror;
  decltype(&::av_log_set_callback) av_log_set_callback;
  decltype(&::av_log_format_line2) av_log_format_line2;
};

/// The FFmpeg functions, loaded once per process (thread-safe; the libraries stay loaded). `recording` is the .mkv
/// being imported: when a library or a function is missing, throws recal::Error (kind kRuntime: the environment
/// lacks a library, the file may be fine) naming it, saying that reading Azure Kinect recordings needs FFmpeg's
/// libavformat (its Debian package) and what the dynamic loader reported. A later call tries to load again.
const FfmpegLibrary& ffmpeg_library(const std::string& recording);

}  // namespace recal::io_detail
