// PNG (and JPEG colour) frames through the recording reader. The first input byte chooses the file it becomes in
// a 16x12 recording (0: the depth image, 1: the IR image, 2: the colour image, beside a valid depth image); the
// rest is the file. What the reader accepts has the calibration's size.
#include <opencv2/imgcodecs.hpp>

#include "fuzz_target.hpp"
#include "recal/io/image_io.hpp"
#include "recal/io/recording.hpp"

namespace {

using namespace recal;
namespace fs = std::filesystem;

constexpr int kWidth = 16, kHeight = 12;
const char* const kSlots[] = {"depth", "ir", "color"};

Calibration small_calibration() {
  Calibration c;
  c.camera.width = kWidth;
  c.camera.height = kHeight;
  c.camera.fx = c.camera.fy = 20;
  c.camera.cx = 7.5;
  c.camera.cy = 5.5;
  return c;
}

DepthImage ramp(std::uint16_t start) {
  DepthImage image(kWidth, kHeight);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = static_cast<std::uint16_t>(start + 37 * i);
  return image;
}

std::string with_slot(char slot, const std::string& file) { return std::string(1, slot) + file; }

void write_seeds(const fs::path& dir) {
  fuzz::write_seed(dir, "depth.bin", with_slot(0, encode_png16(ramp(500))));
  fuzz::write_seed(dir, "depth_zeros.bin", with_slot(0, encode_png16(DepthImage(kWidth, kHeight, 0))));
  fuzz::write_seed(dir, "ir.bin", with_slot(1, encode_png16(ramp(20))));
  ColorImage colour(kWidth, kHeight);
  for (std::size_t i = 0; i < colour.pixels.size(); ++i) {
    colour.pixels[i] = {static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(3 * i), 200};
  }
  fuzz::write_seed(dir, "color.bin", with_slot(2, encode_color_png(colour)));
  fuzz::write_seed(dir, "grey_as_color.bin", with_slot(2, encode_gray_png(GrayImage(kWidth, kHeight, 99))));
  std::vector<unsigned char> jpeg;
  cv::imencode(".jpg", cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(10, 120, 240)), jpeg);
  fuzz::write_seed(dir, "color_jpeg.bin", with_slot(2, std::string(jpeg.begin(), jpeg.end())));
  // An 8-bit image where depth needs 16 bits.
  fuzz::write_seed(dir, "depth_8bit.bin", with_slot(0, encode_gray_png(GrayImage(kWidth, kHeight, 7))));
}

const fs::path& recording() {
  static const fs::path dir = [] {
    const fs::path d = fuzz::scratch_dir() / "recording";
    RecordingWriter writer(d, small_calibration());
    return d;
  }();
  return dir;
}

void fuzz_one(std::string_view input) {
  if (input.empty()) return;
  const int slot = static_cast<unsigned char>(input[0]) % 3;
  const fs::path& dir = recording();
  std::error_code ec;
  fs::remove_all(dir / "ir", ec);
  fs::remove_all(dir / "color", ec);
  static const std::string valid_depth = encode_png16(ramp(800));
  fuzz::write_scratch_file("recording/depth/000000.png", slot == 0 ? input.substr(1) : std::string_view(valid_depth));
  if (slot > 0) fuzz::write_scratch_file(std::string("recording/") + kSlots[slot] + "/000000.png", input.substr(1));
  const RecordingReader reader(dir);
  const Frame frame = reader.read_frame(0);
  fuzz::check(frame.depth.same_size(kWidth, kHeight) && frame.depth.pixels.size() == kWidth * kHeight,
              "a depth image of another size than the calibration's was accepted");
  if (frame.ir) fuzz::check(frame.ir->same_size(frame.depth), "an IR image of another size was accepted");
  if (frame.color) fuzz::check(frame.color->same_size(frame.depth), "a colour image of another size was accepted");
}

}  // namespace

RECAL_FUZZ_TARGET(write_seeds, fuzz_one)
