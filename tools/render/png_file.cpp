// PNG encoding and decoding of RGB8 frames with libpng, and atomic PNG files.
#include "tools/render/png_file.h"

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <png.h>
#include <unistd.h>

#include "engine/atomic_output.h"
#include "tools/render/fd_write.h"

namespace ftasim::render {

namespace {

// Speed over size: a sink writes every frame in the render loop. On a 1280x720 render-like frame
// (PngFile.WriteTimeOf1280x720 in tests/tools/render/png_file_test.cpp prints both figures), this
// machine (2 shared cores) took 34-53 ms with libpng's defaults (zlib level 6, adaptive filters;
// 99 kB) and 8-9 ms (up to 16 under load) with level 2 and the Sub filter alone (147 kB). In a
// standalone comparison on the same frame, levels 1 and 3 with Sub took within 10 % of level 2
// (157 and 128 kB), no filter 5 % less time (183 kB), Up or Paeth more time and bytes, and Z_RLE
// more bytes. Sub turns the smooth shading of a render into runs of small differences for zlib;
// adaptive filtering (all five filters tried on every row) cost about as much as level 6 did.
constexpr int kZlibLevel = 2;
constexpr int kPngFilters = PNG_FILTER_SUB;
// Larger than libpng's 8 KiB so that zlib is called, and output appended, less often.
constexpr std::size_t kZlibBufferBytes = 256 * 1024;
// 16384 x 16384: far past any render, and keeps width x height x 3 well inside size_t and int.
constexpr std::uint32_t kMaxSidePx = 16384;

// libpng reports errors through callbacks; they record the message and longjmp back to the
// setjmp in encode_rows / decode_rows, whose frames hold no C++ objects that need destroying.
struct PngCallbacks {
  char message[256] = "";
  std::vector<std::uint8_t>* out = nullptr;  // encoding
  const std::uint8_t* in = nullptr;          // decoding: the whole file in memory
  std::size_t in_size = 0, in_offset = 0;
};

[[noreturn]] void on_png_error(png_structp png, png_const_charp message) {
  auto* cb = static_cast<PngCallbacks*>(png_get_error_ptr(png));
  std::snprintf(cb->message, sizeof cb->message, "%s", message);
  std::longjmp(png_jmpbuf(png), 1);
}

void on_png_warning(png_structp, png_const_charp) {}  // warnings never change the pixels

void on_png_write(png_structp png, png_bytep data, png_size_t size) {
  auto* cb = static_cast<PngCallbacks*>(png_get_io_ptr(png));
  bool ok = true;
  try {
    cb->out->insert(cb->out->end(), data, data + size);
  } catch (...) {  // no exception may cross libpng's C frames
    ok = false;
  }
  if (!ok) png_error(png, "out of memory");
}

void on_png_flush(png_structp) {}

void on_png_read(png_structp png, png_bytep data, png_size_t size) {
  auto* cb = static_cast<PngCallbacks*>(png_get_io_ptr(png));
  if (cb->in_size - cb->in_offset < size) png_error(png, "file ends early (truncated)");
  std::memcpy(data, cb->in + cb->in_offset, size);
  cb->in_offset += size;
}

bool encode_rows(png_structp png, png_infop info, const Image& image, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, kZlibLevel);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, kPngFilters);
  png_set_compression_buffer_size(png, kZlibBufferBytes);
  png_set_rows(png, info, rows);
  png_write_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  return true;
}

// Reads the header, sets the transforms to RGB8, sizes `image` and reads the pixels into it.
bool decode_rows(png_structp png, png_infop info, Image* image, std::vector<png_bytep>* rows, const char** problem) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_info(png, info);
  const png_uint_32 width = png_get_image_width(png, info), height = png_get_image_height(png, info);
  if (width == 0 || height == 0 || width > kMaxSidePx || height > kMaxSidePx) {
    *problem = "image size not supported";
    return false;
  }
  const int colour = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (colour == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (depth == 16) png_set_scale_16(png);
  if (colour & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
  if (colour == PNG_COLOR_TYPE_GRAY || colour == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_rowbytes(png, info) != std::size_t{width} * 3) {
    *problem = "cannot convert to 8-bit RGB";
    return false;
  }
  image->width = static_cast<int>(width);
  image->height = static_cast<int>(height);
  image->rgb.resize(std::size_t{width} * height * 3);
  rows->resize(height);
  for (png_uint_32 y = 0; y < height; ++y) (*rows)[y] = image->rgb.data() + std::size_t{y} * width * 3;
  png_read_image(png, rows->data());
  png_read_end(png, nullptr);
  return true;
}

}  // namespace

std::vector<std::uint8_t> encode_png(const Image& image, const std::string& name_for_errors) {
  if (image.width <= 0 || image.height <= 0 || static_cast<std::uint32_t>(image.width) > kMaxSidePx ||
      static_cast<std::uint32_t>(image.height) > kMaxSidePx)
    throw RenderOutputError(name_for_errors, "image size " + std::to_string(image.width) + "x" +
                                                 std::to_string(image.height) + " not supported");
  const std::size_t row_bytes = std::size_t(image.width) * 3;
  if (image.rgb.size() != row_bytes * std::size_t(image.height))
    throw RenderOutputError(name_for_errors, "image holds " + std::to_string(image.rgb.size()) + " bytes, not " +
                                                 std::to_string(image.width) + "x" + std::to_string(image.height) +
                                                 "x3");
  std::vector<png_bytep> rows(std::size_t(image.height));
  // libpng only reads the rows; its API takes them as non-const.
  auto* pixels = const_cast<std::uint8_t*>(image.rgb.data());
  for (std::size_t y = 0; y < rows.size(); ++y) rows[y] = pixels + y * row_bytes;

  std::vector<std::uint8_t> out;
  out.reserve(image.rgb.size() / 2 + 1024);
  PngCallbacks cb;
  cb.out = &out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &cb, on_png_error, on_png_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    throw RenderOutputError(name_for_errors, "cannot start libpng (out of memory)");
  }
  png_set_write_fn(png, &cb, on_png_write, on_png_flush);
  const bool ok = encode_rows(png, info, image, rows.data());
  png_destroy_write_struct(&png, &info);
  if (!ok) throw RenderOutputError(name_for_errors, std::string("cannot encode PNG: ") + cb.message);
  return out;
}

void write_png(const std::string& path, const Image& image) {
  const std::vector<std::uint8_t> bytes = encode_png(image, path);
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw RenderOutputError(path, "cannot write: a folder of that name exists");
  try {
    engine::AtomicOutput out(path, engine::AtomicOutput::Kind::File);
    // Written on a duplicate so that its close, which reports delayed write errors, is checked
    // while `out` keeps the temporary owned.
    const int fd = out.duplicate_fd();
    int err = write_all(fd, bytes.data(), bytes.size());
    if (::close(fd) != 0 && err == 0) err = errno;
    if (err != 0) throw RenderOutputError(path, std::string("cannot write: ") + std::strerror(err));  // `out` removes it
    out.commit();
  } catch (const engine::AtomicOutputError& e) {
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    if (e.step() == engine::AtomicOutputError::Step::Create && e.error() == ENOENT && !parent.empty() &&
        !std::filesystem::exists(parent, ec))
      throw RenderOutputError(path, "folder " + parent.string() + " does not exist");
    throw RenderOutputError(path, std::string("cannot write: ") + std::strerror(e.error()));
  }
}

Image read_png(const std::string& path) {
  std::vector<std::uint8_t> file;
  {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw RenderOutputError(path, std::string("cannot read: ") + std::strerror(errno));
    std::uint8_t chunk[65536];
    std::size_t n;
    while ((n = std::fread(chunk, 1, sizeof chunk, f)) > 0) file.insert(file.end(), chunk, chunk + n);
    const bool failed = std::ferror(f) != 0;
    std::fclose(f);
    if (failed) throw RenderOutputError(path, "cannot read: I/O error");
  }
  if (file.size() < 8 || png_sig_cmp(file.data(), 0, 8) != 0) throw RenderOutputError(path, "not a PNG file");

  PngCallbacks cb;
  cb.in = file.data();
  cb.in_size = file.size();
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &cb, on_png_error, on_png_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    throw RenderOutputError(path, "cannot start libpng (out of memory)");
  }
  png_set_read_fn(png, &cb, on_png_read);
  Image image;
  std::vector<png_bytep> rows;
  const char* problem = nullptr;
  bool ok = false;
  try {
    ok = decode_rows(png, info, &image, &rows, &problem);
  } catch (...) {  // sizing the image can throw std::bad_alloc
    png_destroy_read_struct(&png, &info, nullptr);
    throw;
  }
  png_destroy_read_struct(&png, &info, nullptr);
  if (!ok) throw RenderOutputError(path, std::string("cannot decode PNG: ") + (problem ? problem : cb.message));
  return image;
}

}  // namespace ftasim::render
