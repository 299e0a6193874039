#include "tracker/opencv_io.hpp"

#include <dlfcn.h>

namespace mint::tracker {

namespace {

// Where the build put the plug-in (CMake passes its path); else the dynamic
// loader's search path.
#ifndef MINT_OPENCV_IO_PLUGIN
#define MINT_OPENCV_IO_PLUGIN "libmint_opencv_io.so"
#endif

struct LoadedPlugin {
  const OpenCvIoEntryPoints* entry = nullptr;
  std::string error;
};

LoadedPlugin load_plugin() {
  LoadedPlugin loaded;
  void* handle = dlopen(MINT_OPENCV_IO_PLUGIN, RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    loaded.error = dlerror();
    return loaded;
  }
  auto get = reinterpret_cast<const OpenCvIoEntryPoints* (*)()>(dlsym(handle, "mint_opencv_io_v1"));
  if (!get) {
    loaded.error = dlerror();
    return loaded;
  }
  loaded.entry = get();
  return loaded;
}

const OpenCvIoEntryPoints& plugin() {
  // Loaded once per process and never unloaded, like a linked library (the
  // dynamic loader's state, not ours).
  static const LoadedPlugin loaded = load_plugin();
  if (!loaded.entry)
    throw FrameSourceError("image and video input need the plug-in " + std::string(MINT_OPENCV_IO_PLUGIN) +
                           " (OpenCV imgcodecs and videoio), which cannot be loaded (" + loaded.error +
                           "): rebuild with ./mint setup");
  return *loaded.entry;
}

}  // namespace

cv::Mat read_image_file(const std::string& path, int imread_flags) { return plugin().read_image(path, imread_flags); }

std::unique_ptr<FrameSource> open_capture_source(const std::string& id, const std::string& uri,
                                                 cv::Size expected_size) {
  if (uri.empty() || uri == "virtual")
    throw FrameSourceError("camera '" + id + "': '" + (uri.empty() ? std::string("(empty)") : uri) +
                           "' is not a capture source (virtual cameras need a Scene)");
  return plugin().open_capture(id, uri, expected_size);
}

}  // namespace mint::tracker
