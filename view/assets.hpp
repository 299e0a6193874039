#pragma once
// The page's files, embedded at build time (embed_assets.cmake) so the view
// works offline and from any directory.
#include <cstddef>

namespace mint::view {

struct Asset {
  const char* path;  // URL path, e.g. "/view.js"
  const char* type;  // MIME type
  const char* body;
  std::size_t size;
};

extern const Asset kAssets[];
extern const std::size_t kAssetCount;

}  // namespace mint::view
