#pragma once
// An image file's size read from its header, before any decoder allocates the pixels: a 20000 x
// 20000 PNG of a few hundred kilobytes would otherwise be decoded into 400 MB (OpenCV's own
// limit, OPENCV_IO_MAX_IMAGE_PIXELS, is 2^30 pixels and is read once when the library loads).
#include <cstdint>
#include <optional>
#include <string>

namespace birdseye::util {

// The most pixels (width x height) an image file may hold to be decoded: 64 Mpx, above the
// largest Raspberry Pi camera (64 MP, 9152 x 6944 = 63.6 Mpx) and 16 times a 4K frame.
inline constexpr int64_t kMaxImagePixels = int64_t{64} << 20;

struct ImageHeader {
  std::string format;  // "PNG", "JPEG", "BMP", "PNM", "TIFF"
  int64_t width = 0;   // px
  int64_t height = 0;  // px
};

// The size in path's header: PNG (IHDR), JPEG (the first SOFn), BMP, PNM (P1..P6) or TIFF (the
// first IFD's ImageWidth, ImageLength). nullopt with the reason in *why for an unreadable file,
// another format, or a truncated or malformed header. Reads only the header (TIFF: its first IFD).
std::optional<ImageHeader> ReadImageHeader(const std::string& path, std::string* why);
// The same from an image file's bytes in memory (a file already read, a network reply).
std::optional<ImageHeader> ReadImageHeaderBytes(const std::string& bytes, std::string* why);

// True when path's header is readable and gives 1..max_pixels pixels; otherwise false with the
// reason in *why ("20000x20000 px (400000000 pixels) exceeds the 67108864-pixel limit").
bool CheckImageFile(const std::string& path, int64_t max_pixels, std::string* why);
// The same for an image file's bytes in memory.
bool CheckImageBytes(const std::string& bytes, int64_t max_pixels, std::string* why);

}  // namespace birdseye::util
