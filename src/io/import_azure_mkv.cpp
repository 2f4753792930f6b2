// Azure Kinect recordings (k4arecord's Matroska layout, "Azure Kinect DK recording file format"): video tracks
// titled COLOR, DEPTH and IR; DEPTH and IR hold one raw 16-bit frame per block under the FourCC "b16g" (16-bit grey,
// big-endian), depth in millimetres with 0 = no measurement; the tags K4A_DEPTH_MODE and K4A_IR_MODE name the mode;
// the factory calibration is attached as calibration.json. Read with FFmpeg's libavformat, packets only: the raw
// frames need no decoder. FFmpeg is loaded on the first import (ffmpeg_library.hpp).
#include <algorithm>
#include <cstdarg>
#include <limits>
#include <cstdio>
#include <deque>
#include <mutex>
#include <optional>
#include <vector>

#include "ffmpeg_library.hpp"
#include "file_bytes.hpp"
#include "import_common.hpp"
#include "json_fields.hpp"
#include "recal/core/error.hpp"
#include "recal/core/log.hpp"

namespace recal {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace io_detail;

namespace {

struct FfmpegMessage {
  int level;
  std::string text;
};
// The demuxer reports a file that ends inside a block only through its log (and then drops the block), so the
// messages logged while this thread reads a recording are collected and judged afterwards.
thread_local std::vector<FfmpegMessage>* collected_messages = nullptr;
// The loaded FFmpeg the log callback formats with; set before the callback is installed.
const FfmpegLibrary* logging_ffmpeg = nullptr;

// FFmpeg prints to stderr by default; a library must not, so its messages go to recal's sink at debug level.
void forward_ffmpeg_log(void* avcl, int level, const char* format, va_list arguments) {
  if (level > AV_LOG_WARNING) return;
  char line[512];
  int print_prefix = 1;
  logging_ffmpeg->av_log_format_line2(avcl, level, format, arguments, line, sizeof line, &print_prefix);
  std::string message(line);
  while (!message.empty() && (message.back() == '\n' || message.back() == '\r')) message.pop_back();
  if (collected_messages) collected_messages->push_back({level, message});
  log(LogLevel::kDebug, "FFmpeg: " + message);
}

class CollectFfmpegMessages {
 public:
  CollectFfmpegMessages() { collected_messages = &messages_; }
  ~CollectFfmpegMessages() { collected_messages = nullptr; }
  CollectFfmpegMessages(const CollectFfmpegMessages&) = delete;
  CollectFfmpegMessages& operator=(const CollectFfmpegMessages&) = delete;

  /// The first message that means the file is damaged: an error, or the demuxer's note that the file ended early.
  std::optional<std::string> damage() const {
    for (const FfmpegMessage& m : messages_) {
      if (m.level <= AV_LOG_ERROR || m.text.find("ended prematurely") != std::string::npos ||
          m.text.find("runcated") != std::string::npos) {
        const std::size_t bracket = m.text.find("] ");
        return bracket == std::string::npos ? m.text : m.text.substr(bracket + 2);
      }
    }
    return std::nullopt;
  }

 private:
  std::vector<FfmpegMessage> messages_;
};

void route_ffmpeg_logging(const FfmpegLibrary& av) {
  static std::once_flag once;
  std::call_once(once, [&av] {
    logging_ffmpeg = &av;
    av.av_log_set_callback(forward_ffmpeg_log);
  });
}

std::string av_error(const FfmpegLibrary& av, int code) {
  char buffer[AV_ERROR_MAX_STRING_SIZE] = {0};
  av.av_strerror(code, buffer, sizeof buffer);
  return buffer;
}

std::string tag(const FfmpegLibrary& av, const AVDictionary* metadata, const char* key) {
  const AVDictionaryEntry* e = av.av_dict_get(metadata, key, nullptr, 0);
  return e && e->value ? e->value : "";
}

class Demuxer {
 public:
  explicit Demuxer(const fs::path& file) : name_(file.string()), av_(ffmpeg_after_reading(file)) {
    route_ffmpeg_logging(av_);
    const int rc = av_.avformat_open_input(&context_, file.c_str(), nullptr, nullptr);
    if (rc < 0) throw Error(name_, "cannot open as a Matroska recording (" + av_error(av_, rc) + ")");
    // The destructor does not run for a constructor that throws: the context is closed here on those paths.
    if (std::string(context_->iformat->name).find("matroska") == std::string::npos) {
      const std::string format = context_->iformat->name;
      av_.avformat_close_input(&context_);
      throw Error(name_, "not a Matroska file (FFmpeg reads it as " + format + ")");
    }
    packet_ = av_.av_packet_alloc();
    if (!packet_) {
      av_.avformat_close_input(&context_);
      throw Error(name_, "out of memory", ErrorKind::kRuntime);
    }
  }
  ~Demuxer() {
    av_.av_packet_free(&packet_);
    av_.avformat_close_input(&context_);
  }
  Demuxer(const Demuxer&) = delete;
  Demuxer& operator=(const Demuxer&) = delete;

  const FfmpegLibrary& ffmpeg() const { return av_; }
  AVFormatContext* context() const { return context_; }
  /// The next packet, or nullptr at the end of the file.
  const AVPacket* next() {
    av_.av_packet_unref(packet_);
    const int rc = av_.av_read_frame(context_, packet_);
    if (rc == AVERROR_EOF) return nullptr;
    if (rc < 0) throw Error(name_, "corrupt or truncated recording (" + av_error(av_, rc) + ")");
    return packet_;
  }

 private:
  // A missing or unreadable file in recal's words, before FFmpeg is loaded and opens it.
  static const FfmpegLibrary& ffmpeg_after_reading(const fs::path& file) {
    read_file_bytes(file);
    return ffmpeg_library(file.string());
  }

  std::string name_;
  const FfmpegLibrary& av_;
  AVFormatContext* context_ = nullptr;
  AVPacket* packet_ = nullptr;
};

struct Track {
  int stream = -1;
  int width = 0, height = 0;
  double time_base_s = 0;
};

Track find_track(const FfmpegLibrary& av, AVFormatContext* context, const char* title, const char* k4a_tag,
                 const std::string& name) {
  for (unsigned i = 0; i < context->nb_streams; ++i) {
    const AVStream* s = context->streams[i];
    if (s->codecpar->codec_type != AVMEDIA_TYPE_VIDEO) continue;
    if (tag(av, s->metadata, "title") != title && tag(av, s->metadata, k4a_tag).empty()) continue;
    const std::uint32_t fourcc = s->codecpar->codec_tag;
    if (fourcc != MKTAG('b', '1', '6', 'g')) {
      char text[5] = {static_cast<char>(fourcc), static_cast<char>(fourcc >> 8), static_cast<char>(fourcc >> 16),
                      static_cast<char>(fourcc >> 24), 0};
      throw Error(name, std::string("the ") + title + " track is not raw 16-bit grey (FourCC b16g) but \"" + text +
                            "\"");
    }
    Track t;
    t.stream = static_cast<int>(i);
    t.width = s->codecpar->width;
    t.height = s->codecpar->height;
    t.time_base_s = av_q2d(s->time_base);
    if (t.width <= 0 || t.height <= 0) throw Error(name, std::string("the ") + title + " track has no frame size");
    return t;
  }
  return {};
}

json factory_calibration(const FfmpegLibrary& av, AVFormatContext* context, const fs::path& file,
                         std::vector<std::string>& notes) {
  for (unsigned i = 0; i < context->nb_streams; ++i) {
    const AVStream* s = context->streams[i];
    if (s->codecpar->codec_type != AVMEDIA_TYPE_ATTACHMENT || tag(av, s->metadata, "filename") != "calibration.json") {
      continue;
    }
    const std::string text(reinterpret_cast<const char*>(s->codecpar->extradata),
                           static_cast<std::size_t>(std::max(0, s->codecpar->extradata_size)));
    notes.push_back("intrinsics from the factory calibration attached to the recording");
    return parse_json(text, file.string() + ": the attached calibration.json");
  }
  const fs::path beside = file.parent_path() / "calibration.json";
  std::error_code ec;
  if (fs::exists(beside, ec)) {
    notes.push_back("intrinsics from " + beside.string() + " (the recording has no attached calibration)");
    return read_json_file(beside);
  }
  throw Error(file.string(), "no factory calibration: neither attached to the recording nor calibration.json beside it");
}

DepthImage big_endian_frame(const AVPacket& packet, const Track& track, const char* title, std::size_t index,
                            const std::string& name) {
  const std::size_t expected = static_cast<std::size_t>(track.width) * static_cast<std::size_t>(track.height) * 2;
  if (static_cast<std::size_t>(packet.size) != expected) {
    throw Error(name, std::string(title) + " frame " + std::to_string(index) + " has " + std::to_string(packet.size) +
                          " bytes, a " + std::to_string(track.width) + "x" + std::to_string(track.height) +
                          " 16-bit frame has " + std::to_string(expected) + " (truncated or corrupt recording?)");
  }
  DepthImage image(track.width, track.height);
  const std::uint8_t* p = packet.data;
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    image.pixels[i] = static_cast<std::uint16_t>((p[2 * i] << 8) | p[2 * i + 1]);
  }
  return image;
}

struct ModeGeometry {
  AzureDepthMode mode;
  const char* name;
  int binning;             // 1 or 2 (2x2 binned)
  int crop_x, crop_y;      // first output pixel in the binned sensor image
  int width, height;       // output size
};

// The depth modes of the 1024x1024 depth sensor: NFOV modes crop a window around the optical centre.
constexpr ModeGeometry kModes[] = {
    {AzureDepthMode::kNfov2x2Binned, "NFOV_2X2BINNED", 2, 96, 90, 320, 288},
    {AzureDepthMode::kNfovUnbinned, "NFOV_UNBINNED", 1, 192, 180, 640, 576},
    {AzureDepthMode::kWfov2x2Binned, "WFOV_2X2BINNED", 2, 0, 0, 512, 512},
    {AzureDepthMode::kWfovUnbinned, "WFOV_UNBINNED", 1, 0, 0, 1024, 1024},
    {AzureDepthMode::kPassiveIr, "PASSIVE_IR", 1, 0, 0, 1024, 1024},
};

const ModeGeometry& geometry(AzureDepthMode mode) {
  for (const ModeGeometry& g : kModes) {
    if (g.mode == mode) return g;
  }
  return kModes[1];
}

}  // namespace

AzureDepthMode azure_depth_mode_from_string(std::string_view name, const std::string& context) {
  for (const ModeGeometry& g : kModes) {
    if (name == g.name) return g.mode;
  }
  throw Error(context, "unknown Azure Kinect depth mode \"" + std::string(name) + "\"");
}

std::pair<int, int> azure_depth_mode_size(AzureDepthMode mode) {
  const ModeGeometry& g = geometry(mode);
  return {g.width, g.height};
}

Intrinsics azure_kinect_depth_intrinsics(const json& j, AzureDepthMode mode, const std::string& context) {
  require_object(j, "the factory calibration", context);
  const json& info = require_field(j, "CalibrationInformation", "CalibrationInformation", context);
  require_object(info, "CalibrationInformation", context);
  const json& cameras = require_field(info, "Cameras", "CalibrationInformation.Cameras", context);
  if (!cameras.is_array()) throw Error(context, "CalibrationInformation.Cameras must be an array");
  auto is_depth_camera = [](const json& camera) {
    if (!camera.is_object()) return false;
    const auto purpose = camera.find("Purpose");
    return purpose != camera.end() && *purpose == "CALIBRATION_CameraPurposeDepth";
  };
  const auto found = std::find_if(cameras.begin(), cameras.end(), is_depth_camera);
  if (found == cameras.end()) {
    throw Error(context, "no camera with Purpose CALIBRATION_CameraPurposeDepth in CalibrationInformation.Cameras");
  }
  const json& depth_camera = *found;
  const json* depth = &depth_camera;
  const std::string field = "CalibrationInformation.Cameras[depth]";
  const json& intrinsics = require_field(*depth, "Intrinsics", field + ".Intrinsics", context);
  require_object(intrinsics, field + ".Intrinsics", context);
  const std::string model =
      string_value(require_field(intrinsics, "ModelType", field + ".Intrinsics.ModelType", context),
                   field + ".Intrinsics.ModelType", context);
  if (model != "CALIBRATION_LensDistortionModelBrownConrady") {
    throw Error(context, field + ".Intrinsics.ModelType is " + model + "; recal reads the Brown-Conrady model only");
  }
  const json& parameters = require_field(intrinsics, "ModelParameters", field + ".Intrinsics.ModelParameters", context);
  if (!parameters.is_array() || parameters.size() < 14) {
    throw Error(context, field + ".Intrinsics.ModelParameters must hold 14 numbers");
  }
  double p[14];
  for (std::size_t i = 0; i < 14; ++i) {
    p[i] = finite_number(parameters[i], field + ".Intrinsics.ModelParameters[" + std::to_string(i) + "]", context);
  }
  const int sensor_width = static_cast<int>(
      integer(require_field(*depth, "SensorWidth", field + ".SensorWidth", context), field + ".SensorWidth", context, 1, 65536));
  const int sensor_height = static_cast<int>(integer(require_field(*depth, "SensorHeight", field + ".SensorHeight", context),
                                                     field + ".SensorHeight", context, 1, 65536));
  if (sensor_width != 1024 || sensor_height != 1024) {
    throw Error(context, field + " describes a " + std::to_string(sensor_width) + "x" + std::to_string(sensor_height) +
                             " sensor; the Azure Kinect depth sensor is 1024x1024");
  }
  // Order of ModelParameters: cx cy fx fy k1 k2 k3 k4 k5 k6 codx cody p2 p1.
  const double cx_n = p[0], cy_n = p[1], fx_n = p[2], fy_n = p[3];
  if (p[10] != 0 || p[11] != 0) {
    throw Error(context, field + " has a centre of distortion (codx, cody), which only the Rational 6KT model uses");
  }
  const ModeGeometry& g = geometry(mode);
  const double binned_width = static_cast<double>(sensor_width) / g.binning;
  const double binned_height = static_cast<double>(sensor_height) / g.binning;
  Intrinsics k;
  k.width = g.width;
  k.height = g.height;
  // Normalised coordinates put the sensor's first pixel at [0, 1/width); recal (like OpenCV) puts pixel centres at
  // integers, hence the half pixel. The crop moves the origin to the mode's first pixel.
  k.fx = fx_n * binned_width;
  k.fy = fy_n * binned_height;
  k.cx = cx_n * binned_width - 0.5 - g.crop_x;
  k.cy = cy_n * binned_height - 0.5 - g.crop_y;
  k.distortion.k1 = p[4];
  k.distortion.k2 = p[5];
  k.distortion.k3 = p[6];
  k.distortion.k4 = p[7];
  k.distortion.k5 = p[8];
  k.distortion.k6 = p[9];
  k.distortion.p2 = p[12];
  k.distortion.p1 = p[13];
  k.validate(context);
  return k;
}

namespace io_detail {

ImportResult import_azure_mkv(const fs::path& input, const fs::path& output, const ImportOptions& options) {
  ImportResult result;
  const std::string name = input.string();
  const CollectFfmpegMessages messages;
  Demuxer demuxer(input);
  const FfmpegLibrary& av = demuxer.ffmpeg();
  AVFormatContext* context = demuxer.context();
  const Track depth = find_track(av, context, "DEPTH", "K4A_DEPTH_TRACK", name);
  if (depth.stream < 0) throw Error(name, "the recording has no DEPTH track (recorded with depth off or PASSIVE_IR?)");
  const Track ir = find_track(av, context, "IR", "K4A_IR_TRACK", name);
  if (ir.stream >= 0 && (ir.width != depth.width || ir.height != depth.height)) {
    throw Error(name, "IR and DEPTH tracks differ in size");
  }

  std::string mode_name = tag(av, context->streams[depth.stream]->metadata, "K4A_DEPTH_MODE");
  if (mode_name.empty()) mode_name = tag(av, context->metadata, "K4A_DEPTH_MODE");
  AzureDepthMode mode = AzureDepthMode::kNfovUnbinned;
  if (!mode_name.empty()) {
    mode = azure_depth_mode_from_string(mode_name, name + ": K4A_DEPTH_MODE");
  } else {
    bool found = false;
    for (const ModeGeometry& g : kModes) {
      if (g.width == depth.width && g.height == depth.height && g.mode != AzureDepthMode::kPassiveIr) {
        mode = g.mode;
        found = true;
        break;
      }
    }
    if (!found) throw Error(name, "no K4A_DEPTH_MODE tag and the frame size matches no depth mode");
    result.notes.push_back(std::string("no K4A_DEPTH_MODE tag: mode ") + geometry(mode).name + " told from the frame size");
  }
  const auto [mode_width, mode_height] = azure_depth_mode_size(mode);
  if (mode_width != depth.width || mode_height != depth.height) {
    throw Error(name, "the DEPTH track is " + std::to_string(depth.width) + "x" + std::to_string(depth.height) +
                          " but mode " + mode_name + " gives " + std::to_string(mode_width) + "x" +
                          std::to_string(mode_height));
  }
  Calibration calibration;
  calibration.camera = azure_kinect_depth_intrinsics(factory_calibration(av, context, input, result.notes), mode,
                                                     name + ": factory calibration");
  calibration.depth_scale_m = 0.001;
  calibration.invalid_depth_values = {0};
  result.notes.push_back(std::string("depth mode ") + geometry(mode).name + "; depth in millimetres, 0 = no measurement");
  result.notes.push_back("frame timestamps are the Matroska block times (device time minus K4A_START_OFFSET_NS)");
  for (unsigned i = 0; i < context->nb_streams; ++i) {
    const AVStream* s = context->streams[i];
    if (s->codecpar->codec_type == AVMEDIA_TYPE_VIDEO && tag(av, s->metadata, "title") == "COLOR") {
      result.notes.push_back("the COLOR track was not imported: it is not registered to the depth image");
    }
  }
  result.notes.push_back("no ground truth: Azure Kinect recordings carry no camera pose");
  apply_intrinsics_override(calibration, options, result);

  RecordingWriter writer(output, calibration);
  const std::size_t limit = options.max_frames.value_or(std::numeric_limits<std::size_t>::max());
  // Depth and IR of one capture share a timestamp and lie next to each other in the file; a frame is written once
  // its IR has arrived, or once newer captures show that it will not.
  struct Pending {
    std::int64_t pts;
    Frame frame;
  };
  std::deque<Pending> pending;
  std::size_t accepted = 0, written = 0, without_ir = 0;
  auto flush_front = [&] {
    if (ir.stream >= 0 && !pending.front().frame.ir) ++without_ir;
    writer.write_frame(pending.front().frame);
    pending.pop_front();
    ++written;
  };
  while (const AVPacket* packet = demuxer.next()) {
    const std::int64_t pts = packet->pts != AV_NOPTS_VALUE ? packet->pts : packet->dts;
    if (packet->stream_index == depth.stream) {
      if (accepted == limit) {
        if (!pending.empty() && pts > pending.back().pts) break;  // every kept capture is complete or never will be
        continue;
      }
      Pending p{pts, {}};
      p.frame.index = static_cast<int>(accepted);
      p.frame.timestamp_s = static_cast<double>(pts) * depth.time_base_s;
      p.frame.depth = big_endian_frame(*packet, depth, "DEPTH", accepted, name);
      pending.push_back(std::move(p));
      ++accepted;
    } else if (packet->stream_index == ir.stream && ir.stream >= 0) {
      for (Pending& p : pending) {
        if (p.pts == pts && !p.frame.ir) p.frame.ir = big_endian_frame(*packet, ir, "IR", static_cast<std::size_t>(p.frame.index), name);
      }
      if (accepted == limit && !pending.empty() && pts > pending.back().pts) break;
    } else {
      continue;
    }
    while (!pending.empty() && (pending.front().frame.ir || ir.stream < 0 || pending.size() > 3)) flush_front();
  }
  if (const auto damage = messages.damage()) {
    throw Error(name, "truncated or corrupt recording (FFmpeg: " + *damage + ")");
  }
  while (!pending.empty()) flush_front();
  if (written == 0) throw Error(name, "the DEPTH track holds no frame (empty or truncated recording)");
  if (without_ir > 0) result.notes.push_back(std::to_string(without_ir) + " frames have no IR image");
  result.frames = written;
  result.has_ir = ir.stream >= 0 && without_ir < written;
  return result;
}

}  // namespace io_detail
}  // namespace recal
