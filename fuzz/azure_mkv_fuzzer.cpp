// Azure Kinect Matroska reader (recal convert --format azure-mkv): any bytes in a .mkv file.
//
// Seeds are written with FFmpeg's Matroska muxer in k4arecord's layout: DEPTH and IR tracks of raw big-endian
// 16-bit frames (FourCC b16g) in the smallest depth mode, NFOV_2X2BINNED (320x288), and the factory calibration
// attached as calibration.json.
extern "C" {
#include <libavformat/avformat.h>
#include <libavutil/mem.h>
}

#include <cstring>
#include <nlohmann/json.hpp>
#include <vector>

#include "fuzz_target.hpp"
#include "recal/io/importers.hpp"
#include "recal/io/recording.hpp"

namespace {

using namespace recal;
namespace fs = std::filesystem;

constexpr int kWidth = 320, kHeight = 288;

std::string factory_calibration_text() {
  // Normalised Brown–Conrady parameters: cx cy fx fy k1..k6 codx cody p2 p1.
  const nlohmann::json depth = {
      {"Purpose", "CALIBRATION_CameraPurposeDepth"},
      {"SensorWidth", 1024},
      {"SensorHeight", 1024},
      {"Intrinsics",
       {{"ModelType", "CALIBRATION_LensDistortionModelBrownConrady"},
        {"ModelParameters", {0.5, 0.5, 0.49, 0.49, 0.3, -0.1, 0.01, 0.6, -0.05, 0.002, 0, 0, 1e-5, -2e-5}}}}};
  return nlohmann::json{{"CalibrationInformation", {{"Cameras", {depth}}}}}.dump();
}

class Muxer {
 public:
  explicit Muxer(const fs::path& file) {
    if (avformat_alloc_output_context2(&context_, nullptr, "matroska", file.c_str()) < 0) fail("no Matroska muxer");
    if (avio_open(&context_->pb, file.c_str(), AVIO_FLAG_WRITE) < 0) fail("cannot open the seed file");
  }
  ~Muxer() {
    if (context_) {
      avio_closep(&context_->pb);
      avformat_free_context(context_);
    }
  }
  Muxer(const Muxer&) = delete;
  Muxer& operator=(const Muxer&) = delete;

  AVFormatContext* context() { return context_; }

  int add_b16g_track(const char* title) {
    AVStream* s = avformat_new_stream(context_, nullptr);
    s->codecpar->codec_type = AVMEDIA_TYPE_VIDEO;
    s->codecpar->codec_id = AV_CODEC_ID_RAWVIDEO;
    s->codecpar->codec_tag = MKTAG('b', '1', '6', 'g');
    s->codecpar->width = kWidth;
    s->codecpar->height = kHeight;
    s->time_base = AVRational{1, 1000000};
    av_dict_set(&s->metadata, "title", title, 0);
    return s->index;
  }

  void attach(const char* name, const std::string& bytes) {
    AVStream* s = avformat_new_stream(context_, nullptr);
    s->codecpar->codec_type = AVMEDIA_TYPE_ATTACHMENT;
    s->codecpar->codec_id = AV_CODEC_ID_NONE;
    s->codecpar->extradata = static_cast<std::uint8_t*>(av_mallocz(bytes.size() + AV_INPUT_BUFFER_PADDING_SIZE));
    std::memcpy(s->codecpar->extradata, bytes.data(), bytes.size());
    s->codecpar->extradata_size = static_cast<int>(bytes.size());
    av_dict_set(&s->metadata, "filename", name, 0);
    av_dict_set(&s->metadata, "mimetype", "application/octet-stream", 0);
  }

  void begin() {
    // k4arecord stores raw frames in VFW mode (V_MS/VFW/FOURCC, the FourCC in a BITMAPINFOHEADER). The generic
    // muxer set-up clears a raw video stream's FourCC, so it is put back between set-up and header.
    AVDictionary* options = nullptr;
    av_dict_set(&options, "allow_raw_vfw", "1", 0);
    int rc = avformat_init_output(context_, &options);
    av_dict_free(&options);
    if (rc < 0) fail("cannot set up the Matroska muxer");
    for (unsigned i = 0; i < context_->nb_streams; ++i) {
      AVCodecParameters* p = context_->streams[i]->codecpar;
      if (p->codec_type == AVMEDIA_TYPE_VIDEO) p->codec_tag = MKTAG('b', '1', '6', 'g');
    }
    rc = avformat_write_header(context_, nullptr);
    if (rc < 0) fail("cannot write the Matroska header");
  }

  // One raw frame, big endian, at `pts_us`.
  void write_frame(int stream, std::int64_t pts_us, std::uint16_t base) {
    std::vector<std::uint8_t> data(static_cast<std::size_t>(kWidth) * kHeight * 2);
    for (std::size_t i = 0; i < data.size() / 2; ++i) {
      const auto v = static_cast<std::uint16_t>(base + i % 512);
      data[2 * i] = static_cast<std::uint8_t>(v >> 8);
      data[2 * i + 1] = static_cast<std::uint8_t>(v);
    }
    AVPacket* packet = av_packet_alloc();
    if (av_new_packet(packet, static_cast<int>(data.size())) < 0) fail("out of memory");
    std::memcpy(packet->data, data.data(), data.size());
    packet->stream_index = stream;
    packet->pts = packet->dts =
        av_rescale_q(pts_us, AVRational{1, 1000000}, context_->streams[stream]->time_base);
    packet->flags |= AV_PKT_FLAG_KEY;
    const int rc = av_interleaved_write_frame(context_, packet);
    av_packet_free(&packet);
    if (rc < 0) fail("cannot write a frame");
  }

  void end() {
    if (av_write_trailer(context_) < 0) fail("cannot finish the Matroska file");
  }

 private:
  [[noreturn]] static void fail(const char* what) {
    std::fprintf(stderr, "recal fuzz: mkv seed: %s\n", what);
    std::abort();
  }
  AVFormatContext* context_ = nullptr;
};

void write_recording(const fs::path& file, int frames, bool ir, bool attach_calibration, bool mode_tag) {
  Muxer m(file);
  const int depth = m.add_b16g_track("DEPTH");
  const int ir_track = ir ? m.add_b16g_track("IR") : -1;
  if (mode_tag) av_dict_set(&m.context()->metadata, "K4A_DEPTH_MODE", "NFOV_2X2BINNED", 0);
  if (attach_calibration) m.attach("calibration.json", factory_calibration_text());
  m.begin();
  for (int f = 0; f < frames; ++f) {
    m.write_frame(depth, 200000 * f, static_cast<std::uint16_t>(600 + f));
    if (ir) m.write_frame(ir_track, 200000 * f, static_cast<std::uint16_t>(30 + f));
  }
  m.end();
}

void write_seeds(const fs::path& dir) {
  av_log_set_level(AV_LOG_ERROR);  // the muxer notes that raw video in VFW mode is unusual
  write_recording(dir / "depth_ir.mkv", 1, true, true, true);
  write_recording(dir / "depth_only_untagged.mkv", 1, false, true, false);
  write_recording(dir / "no_frames.mkv", 0, true, true, true);
}

void fuzz_one(std::string_view input) {
  const fs::path file = fuzz::write_scratch_file("input.mkv", input);
  const fs::path output = fuzz::scratch_dir() / "converted";
  std::error_code ec;
  fs::remove_all(output, ec);
  ImportOptions options;
  options.format = DatasetFormat::kAzureMkv;
  options.max_frames = 2;
  const ImportResult result = import_dataset(file, output, options);
  fuzz::check(result.frames >= 1 && result.frames <= 2, "an import wrote no frame or more than --max-frames");
  fuzz::check(RecordingReader(output).frame_count() == result.frames, "the converted recording lost frames");
}

}  // namespace

RECAL_FUZZ_TARGET(write_seeds, fuzz_one)
