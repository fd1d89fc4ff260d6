#include "core/util/image_header.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/util/config_error.h"

namespace birdseye::util {

namespace {

// Reads n bytes at offset; false when the file is shorter.
bool ReadAt(std::istream& in, uint64_t offset, size_t n, std::vector<uint8_t>* out) {
  out->assign(n, 0);
  in.clear();
  in.seekg(static_cast<std::streamoff>(offset));
  if (!in) return false;
  in.read(reinterpret_cast<char*>(out->data()), static_cast<std::streamsize>(n));
  return static_cast<size_t>(in.gcount()) == n;
}

uint32_t Be16(const uint8_t* p) { return (uint32_t{p[0]} << 8) | p[1]; }
uint32_t Be32(const uint8_t* p) { return (Be16(p) << 16) | Be16(p + 2); }
uint32_t Le16(const uint8_t* p) { return (uint32_t{p[1]} << 8) | p[0]; }
uint32_t Le32(const uint8_t* p) { return (Le16(p + 2) << 16) | Le16(p); }

std::optional<ImageHeader> Fail(std::string* why, const std::string& reason) {
  if (why) *why = reason;
  return std::nullopt;
}

std::optional<ImageHeader> Png(std::istream& in, std::string* why) {
  std::vector<uint8_t> b;
  if (!ReadAt(in, 8, 16, &b) || Be32(b.data()) != 13 || std::string(b.begin() + 4, b.begin() + 8) != "IHDR") {
    return Fail(why, "PNG without an IHDR header");
  }
  return ImageHeader{"PNG", Be32(b.data() + 8), Be32(b.data() + 12)};
}

std::optional<ImageHeader> Jpeg(std::istream& in, std::string* why) {
  uint64_t at = 2;
  std::vector<uint8_t> b;
  for (int markers = 0; markers < 10000; ++markers) {
    if (!ReadAt(in, at, 2, &b)) break;
    if (b[0] != 0xFF) return Fail(why, "JPEG with a malformed marker before its frame header");
    uint8_t marker = b[1];
    while (marker == 0xFF) {  // fill bytes
      if (!ReadAt(in, ++at, 2, &b)) return Fail(why, "truncated JPEG header");
      marker = b[1];
    }
    at += 2;
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) continue;  // no length
    if (marker == 0xD9 || marker == 0xDA) break;                          // end of image, start of scan
    if (!ReadAt(in, at, 2, &b)) break;
    const uint32_t length = Be16(b.data());
    if (length < 2) return Fail(why, "JPEG with a malformed segment length");
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      if (length < 7 || !ReadAt(in, at + 2, 5, &b)) return Fail(why, "truncated JPEG frame header");
      return ImageHeader{"JPEG", Be16(b.data() + 3), Be16(b.data() + 1)};
    }
    at += length;
  }
  return Fail(why, "JPEG without a frame header (SOF) before its image data");
}

std::optional<ImageHeader> Bmp(std::istream& in, std::string* why) {
  std::vector<uint8_t> b;
  if (!ReadAt(in, 14, 12, &b)) return Fail(why, "truncated BMP header");
  const uint32_t size = Le32(b.data());
  if (size == 12) return ImageHeader{"BMP", Le16(b.data() + 4), Le16(b.data() + 6)};
  if (size < 40) return Fail(why, "BMP with an unknown header size " + std::to_string(size));
  const int32_t w = static_cast<int32_t>(Le32(b.data() + 4)), h = static_cast<int32_t>(Le32(b.data() + 8));
  // A negative height is a top-down bitmap; its magnitude is the height.
  return ImageHeader{"BMP", w, h < 0 ? -int64_t{h} : int64_t{h}};
}

std::optional<ImageHeader> Pnm(std::istream& in, std::string* why) {
  std::vector<uint8_t> b;
  ReadAt(in, 0, 1024, &b);  // the header fits; a shorter file leaves zeros
  size_t i = 2;
  int64_t values[2] = {0, 0};
  for (int64_t& v : values) {
    while (i < b.size() && (std::isspace(b[i]) || b[i] == '#')) {
      if (b[i] == '#') {
        while (i < b.size() && b[i] != '\n') ++i;
      } else {
        ++i;
      }
    }
    if (i >= b.size() || !std::isdigit(b[i])) return Fail(why, "PNM header without a width and height");
    int digits = 0;
    while (i < b.size() && std::isdigit(b[i])) {
      if (++digits > 12) return Fail(why, "PNM header with an absurd size");
      v = v * 10 + (b[i++] - '0');
    }
  }
  return ImageHeader{"PNM", values[0], values[1]};
}

std::optional<ImageHeader> Tiff(std::istream& in, bool little, std::string* why) {
  auto u16 = [little](const uint8_t* p) { return little ? Le16(p) : Be16(p); };
  auto u32 = [little](const uint8_t* p) { return little ? Le32(p) : Be32(p); };
  std::vector<uint8_t> b;
  if (!ReadAt(in, 4, 4, &b)) return Fail(why, "truncated TIFF header");
  const uint32_t ifd = u32(b.data());
  if (!ReadAt(in, ifd, 2, &b)) return Fail(why, "TIFF whose first IFD is past the end of the file");
  const uint32_t count = u16(b.data());
  if (!ReadAt(in, ifd + 2, size_t{count} * 12, &b)) return Fail(why, "truncated TIFF IFD");
  int64_t w = -1, h = -1;
  for (uint32_t k = 0; k < count; ++k) {
    const uint8_t* e = b.data() + 12 * k;
    const uint32_t tag = u16(e), type = u16(e + 2);
    if (tag != 256 && tag != 257) continue;
    const int64_t v = type == 3 ? u16(e + 8) : type == 4 ? u32(e + 8) : -1;
    if (v < 0) return Fail(why, "TIFF with an image size of an unknown type");
    (tag == 256 ? w : h) = v;
  }
  if (w < 0 || h < 0) return Fail(why, "TIFF without ImageWidth and ImageLength");
  return ImageHeader{"TIFF", w, h};
}

// The header of the image in in (at offset 0).
std::optional<ImageHeader> ReadHeader(std::istream& in, std::string* why) {
  std::vector<uint8_t> b;
  if (!ReadAt(in, 0, 8, &b)) {
    if (!ReadAt(in, 0, 2, &b)) return Fail(why, "not an image (too short for any header)");
    b.resize(8, 0);
  }
  static const std::array<uint8_t, 8> kPng = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (std::equal(kPng.begin(), kPng.end(), b.begin())) return Png(in, why);
  if (b[0] == 0xFF && b[1] == 0xD8) return Jpeg(in, why);
  if (b[0] == 'B' && b[1] == 'M') return Bmp(in, why);
  if (b[0] == 'P' && b[1] >= '1' && b[1] <= '6') return Pnm(in, why);
  if (b[0] == 'I' && b[1] == 'I' && b[2] == 42 && b[3] == 0) return Tiff(in, true, why);
  if (b[0] == 'M' && b[1] == 'M' && b[2] == 0 && b[3] == 42) return Tiff(in, false, why);
  return Fail(why, "not a PNG, JPEG, BMP, PNM or TIFF image");
}

// True when header gives 1..max_pixels pixels; otherwise false with the reason in *why.
bool CheckSize(const ImageHeader& header, int64_t max_pixels, std::string* why) {
  if (header.width < 1 || header.height < 1) {
    return Reject(why, header.format + " header gives an empty image (" + std::to_string(header.width) + "x" +
                           std::to_string(header.height) + " px)");
  }
  // Sides of up to 2^32 each: the product is computed only when both are below the limit.
  const bool small = header.width <= max_pixels && header.height <= max_pixels;
  if (!small || header.width * header.height > max_pixels) {
    const std::string pixels = small ? std::to_string(header.width * header.height) : "more than " + std::to_string(max_pixels);
    return Reject(why, header.format + " of " + std::to_string(header.width) + "x" + std::to_string(header.height) + " px (" + pixels +
                           " pixels) exceeds the limit of " + std::to_string(max_pixels) + " pixels; not decoded");
  }
  return true;
}

}  // namespace

std::optional<ImageHeader> ReadImageHeader(const std::string& path, std::string* why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Fail(why, "cannot open the image file");
  return ReadHeader(in, why);
}

std::optional<ImageHeader> ReadImageHeaderBytes(const std::string& bytes, std::string* why) {
  std::istringstream in(bytes, std::ios::binary);
  return ReadHeader(in, why);
}

bool CheckImageFile(const std::string& path, int64_t max_pixels, std::string* why) {
  const auto header = ReadImageHeader(path, why);
  return header && CheckSize(*header, max_pixels, why);
}

bool CheckImageBytes(const std::string& bytes, int64_t max_pixels, std::string* why) {
  const auto header = ReadImageHeaderBytes(bytes, why);
  return header && CheckSize(*header, max_pixels, why);
}

}  // namespace birdseye::util
