#include "core/util/image_header.h"

#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace birdseye::util {
namespace {

std::string WriteBytes(const std::string& name, const std::vector<uint8_t>& bytes) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return path;
}

void Be32(std::vector<uint8_t>* b, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) b->push_back(static_cast<uint8_t>(v >> s));
}

std::vector<uint8_t> PngHeader(uint32_t w, uint32_t h) {
  std::vector<uint8_t> b = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  Be32(&b, 13);
  for (char c : std::string("IHDR")) b.push_back(static_cast<uint8_t>(c));
  Be32(&b, w);
  Be32(&b, h);
  for (uint8_t v : {8, 0, 0, 0, 0}) b.push_back(v);  // depth, colour type, compression, filter, interlace
  Be32(&b, 0);                                       // CRC (not checked by a size reader)
  return b;
}

TEST(ImageHeader, PngSizeWithoutDecoding) {
  // The attack: a 20000 x 20000 PNG is refused from its 33-byte header alone.
  const std::string path = WriteBytes("huge.png", PngHeader(20000, 20000));
  const auto h = ReadImageHeader(path, nullptr);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->format, "PNG");
  EXPECT_EQ(h->width, 20000);
  EXPECT_EQ(h->height, 20000);
  std::string why;
  EXPECT_FALSE(CheckImageFile(path, kMaxImagePixels, &why));
  EXPECT_NE(why.find("20000x20000 px (400000000 pixels) exceeds the limit"), std::string::npos) << why;
  EXPECT_TRUE(CheckImageFile(WriteBytes("ok.png", PngHeader(1280, 720)), kMaxImagePixels, &why)) << why;
}

TEST(ImageHeader, JpegSkipsSegmentsToTheFrameHeader) {
  // SOI, an APP0 segment of 16 bytes, fill bytes, SOF2 (progressive) of 3000 x 4000 (w x h).
  std::vector<uint8_t> b = {0xFF, 0xD8, 0xFF, 0xE0, 0x00, 0x10};
  for (int i = 0; i < 14; ++i) b.push_back(0);
  for (uint8_t v : {0xFF, 0xFF, 0xC2, 0x00, 0x11, 0x08, 0x0F, 0xA0, 0x0B, 0xB8, 0x03}) b.push_back(v);
  const auto h = ReadImageHeader(WriteBytes("a.jpg", b), nullptr);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->format, "JPEG");
  EXPECT_EQ(h->width, 3000);
  EXPECT_EQ(h->height, 4000);
  // A DHT segment (0xC4) is not a frame header; a scan before any frame header is refused.
  std::string why;
  EXPECT_FALSE(ReadImageHeader(WriteBytes("b.jpg", {0xFF, 0xD8, 0xFF, 0xC4, 0x00, 0x02, 0xFF, 0xDA, 0x00, 0x02}), &why));
  EXPECT_NE(why.find("without a frame header"), std::string::npos) << why;
}

TEST(ImageHeader, BmpPnmTiff) {
  std::vector<uint8_t> bmp = {'B', 'M'};
  bmp.resize(14, 0);
  for (uint8_t v : {40, 0, 0, 0, 0x80, 0x02, 0, 0, 0x20, 0xFE, 0xFF, 0xFF}) bmp.push_back(v);  // 640 x -480 (top-down)
  auto h = ReadImageHeader(WriteBytes("a.bmp", bmp), nullptr);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->width, 640);
  EXPECT_EQ(h->height, 480);
  const std::string pgm = "P5\n# a comment\n 320 240\n255\n";
  h = ReadImageHeader(WriteBytes("a.pgm", std::vector<uint8_t>(pgm.begin(), pgm.end())), nullptr);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->width, 320);
  EXPECT_EQ(h->height, 240);
  // Little-endian TIFF, IFD at 8 with ImageWidth (SHORT 100) and ImageLength (LONG 70000).
  std::vector<uint8_t> tif = {'I', 'I', 42, 0, 8, 0, 0, 0, 2, 0, 0x00, 0x01, 3, 0, 1, 0, 0, 0, 100, 0, 0, 0,
                              0x01, 0x01, 4, 0, 1, 0, 0, 0, 0x70, 0x11, 0x01, 0};
  h = ReadImageHeader(WriteBytes("a.tif", tif), nullptr);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->width, 100);
  EXPECT_EQ(h->height, 70000);
}

TEST(ImageHeader, BytesInMemoryGiveWhatTheFileGives) {
  for (const auto& [name, bytes] : std::vector<std::pair<std::string, std::vector<uint8_t>>>{
           {"ok.png", PngHeader(1280, 720)}, {"huge.png", PngHeader(20000, 20000)}, {"zero.png", PngHeader(0, 10)},
           {"junk.png", {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'}}, {"empty.png", {}}}) {
    const std::string text(bytes.begin(), bytes.end());
    std::string why_file, why_bytes;
    EXPECT_EQ(CheckImageFile(WriteBytes(name, bytes), kMaxImagePixels, &why_file), CheckImageBytes(text, kMaxImagePixels, &why_bytes)) << name;
    EXPECT_EQ(why_file, why_bytes) << name;
    const auto from_bytes = ReadImageHeaderBytes(text, nullptr);
    const auto from_file = ReadImageHeader(WriteBytes(name, bytes), nullptr);
    ASSERT_EQ(from_bytes.has_value(), from_file.has_value()) << name;
    if (from_bytes) EXPECT_EQ(from_bytes->width * 100000 + from_bytes->height, from_file->width * 100000 + from_file->height) << name;
  }
}

TEST(ImageHeader, JunkAndTruncationRefusedWithAReason) {
  std::string why;
  EXPECT_FALSE(ReadImageHeader(WriteBytes("junk.png", {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'}), &why));
  EXPECT_NE(why.find("not a PNG, JPEG"), std::string::npos) << why;
  auto png = PngHeader(10, 10);
  png.resize(20);
  EXPECT_FALSE(ReadImageHeader(WriteBytes("cut.png", png), &why));
  EXPECT_NE(why.find("IHDR"), std::string::npos) << why;
  EXPECT_FALSE(ReadImageHeader(WriteBytes("empty.png", {}), &why));
  EXPECT_FALSE(CheckImageFile(WriteBytes("zero.png", PngHeader(0, 10)), kMaxImagePixels, &why));
  EXPECT_NE(why.find("empty image"), std::string::npos) << why;
  EXPECT_FALSE(ReadImageHeader("/nonexistent/a.png", &why));
}

}  // namespace
}  // namespace birdseye::util
