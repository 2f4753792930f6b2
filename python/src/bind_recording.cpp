// recal.Recording and recal.RecordingWriter: recording format v1 (docs/FORMATS.md).
#include <pybind11/stl.h>

#include <memory>

#include "arrays.hpp"
#include "bindings.hpp"
#include "recal/core/error.hpp"
#include "recal/io/recording.hpp"

namespace recal::python {
namespace {

using namespace pybind11::literals;

// A reader and the frame position an iteration is at.
struct RecordingObject {
  std::unique_ptr<RecordingReader> reader;
};

struct FrameIterator {
  const RecordingReader* reader = nullptr;
  py::object keep_alive;
  std::size_t next = 0;
};

Frame read(const RecordingReader& reader, int index) {
  py::gil_scoped_release unlocked;
  return reader.read_frame(index);
}

}  // namespace

void bind_recording(py::module_& m) {
  py::class_<FrameIterator>(m, "_FrameIterator")
      .def("__iter__", [](FrameIterator& it) -> FrameIterator& { return it; })
      .def("__next__", [](FrameIterator& it) {
        if (it.next >= it.reader->frame_count()) throw py::stop_iteration();
        return read(*it.reader, it.reader->frame_indices()[it.next++]);
      });

  py::class_<RecordingObject>(m, "Recording",
                              "A recording directory (format v1): calibration.json, depth/NNNNNN.png, optional ir/ "
                              "and color/, ground_truth.json. Everything read is validated; problems raise "
                              "recal.BadInputError naming the file. Frames are read on demand.")
      .def(py::init([](const std::string& path, const py::object& calibration) {
             RecordingObject r;
             if (calibration.is_none()) {
               r.reader = std::make_unique<RecordingReader>(path);
             } else {
               r.reader = std::make_unique<RecordingReader>(path, calibration.cast<const CalibrationObject&>().value);
             }
             return r;
           }),
           "path"_a, "calibration"_a = py::none(),
           "Opens a recording. `calibration` is used when the folder has no calibration.json (a stream another "
           "program writes).")
      .def_property_readonly("path", [](const RecordingObject& r) { return r.reader->directory().string(); })
      .def_property_readonly(
          "calibration",
          [](const RecordingObject& r) {
            const bool own = r.reader->own_calibration();
            return CalibrationObject{r.reader->calibration(),
                                     own ? (r.reader->directory() / "calibration.json").string() : ""};
          },
          "The recording's calibration (a copy; its file is the recording's calibration.json).")
      .def_property_readonly("frame_indices", [](const RecordingObject& r) { return r.reader->frame_indices(); },
                             "The frame numbers in depth/, ascending.")
      .def_property_readonly("has_ir", [](const RecordingObject& r) { return r.reader->has_ir(); })
      .def_property_readonly("has_color", [](const RecordingObject& r) { return r.reader->has_color(); })
      .def("__len__", [](const RecordingObject& r) { return r.reader->frame_count(); })
      .def(
          "read_frame", [](const RecordingObject& r, int index) { return read(*r.reader, index); }, "index"_a,
          "Frame `index` (the number in the file name, not a position): raw uint16 depth, IR and colour when "
          "present.")
      .def(
          "read_depth_m",
          [](const RecordingObject& r, int index) {
            return depth_in_metres(read(*r.reader, index).depth, r.reader->calibration());
          },
          "index"_a, "Frame `index`'s depth as float32 metres, NaN where there is no measurement.")
      .def(
          "__iter__",
          [](py::object self) {
            return FrameIterator{self.cast<const RecordingObject&>().reader.get(), self, 0};
          },
          "The frames in order.")
      .def_property_readonly(
          "ground_truth",
          [](const RecordingObject& r) -> py::object {
            const std::optional<GroundTruth> truth = r.reader->ground_truth();
            if (!truth) return py::none();
            py::dict poses;
            for (const FrameTruth& t : truth->frames) poses[py::int_(t.index)] = to_numpy(t.T_world_camera);
            return std::move(poses);
          },
          "{frame index: true T_world_camera (4x4)} from ground_truth.json, or None without one.")
      .def("refresh", [](RecordingObject& r) { return r.reader->refresh(); },
           "Lists depth/ again (a recording that grows while it is read); returns the number of new frames.")
      .def("__repr__", [](const RecordingObject& r) {
        return "recal.Recording('" + r.reader->directory().string() + "', " + std::to_string(r.reader->frame_count()) +
               " frames)";
      });

  py::class_<RecordingWriter>(m, "RecordingWriter",
                              "Writes a recording (format v1) frame by frame, each image replaced atomically and IR "
                              "before depth, so that a reader following it (recal monitor --follow) never sees half "
                              "a frame.")
      .def(py::init([](const std::string& path, const CalibrationObject& calibration) {
             return std::make_unique<RecordingWriter>(path, calibration.value);
           }),
           "path"_a, "calibration"_a, "Creates the directory and writes calibration.json.")
      .def(
          "write_frame",
          [](RecordingWriter& w, const Frame& frame) {
            py::gil_scoped_release unlocked;
            w.write_frame(frame);
          },
          "frame"_a, "Writes the frame's images as <index>.png; sizes must match the calibration.")
      .def_property_readonly("path", [](const RecordingWriter& w) { return w.directory().string(); });
}

}  // namespace recal::python
