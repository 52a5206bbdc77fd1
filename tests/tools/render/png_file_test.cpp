// Tests of tools/render/png_file: bit-exact round trips, deterministic bytes, atomic writes, one-line errors.
#include "tools/render/png_file.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

namespace ftasim::render {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ftasim_png_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<std::uint8_t> slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> entries_of(const fs::path& d) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(d)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

Image random_image(int width, int height, unsigned seed) {
  Image image{width, height, std::vector<std::uint8_t>(std::size_t(width) * height * 3)};
  std::mt19937 rng(seed);
  for (auto& b : image.rgb) b = static_cast<std::uint8_t>(rng() & 0xff);
  return image;
}

// Something like a render: a sky shaded across and down, a ground plane with grid lines and
// uneven light, and shaded balls with hard edges. Every row differs and shading changes along
// rows, so that the compression measured is that of a real frame, neither flat nor noise.
Image render_like_image(int width, int height) {
  Image image{width, height, std::vector<std::uint8_t>(std::size_t(width) * height * 3)};
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      std::uint8_t* p = &image.rgb[(std::size_t(y) * width + x) * 3];
      const double u = double(x) / width, v = double(y) / height;
      if (v < 0.55) {
        p[0] = std::uint8_t(120 + 80 * v + 30 * u);
        p[1] = std::uint8_t(160 + 60 * v - 20 * u * v);
        p[2] = std::uint8_t(230 - 20 * v - 10 * u);
      } else {
        const double depth = 1.0 / (v - 0.5);  // perspective of a flat ground
        const double gx = (x - width / 2.0) / width * depth * 8, gz = depth * 4;
        const bool line = std::abs(gx - std::round(gx)) < 0.02 * depth || std::abs(gz - std::round(gz)) < 0.02 * depth;
        const std::uint8_t shade = std::uint8_t(90 + 60 * v + 20 * std::sin(x * 0.01 + y * 0.013));
        p[0] = line ? 60 : shade;
        p[1] = line ? 60 : std::uint8_t(shade + 10);
        p[2] = line ? 70 : std::uint8_t(shade - 20);
      }
      for (int k = 0; k < 4; ++k) {
        const double cx = width * (0.2 + 0.2 * k), cy = height * 0.45, r = height * 0.08;
        const double dx = x - cx, dy = y - cy;
        if (dx * dx + dy * dy < r * r) {
          const double light = 0.5 + 0.5 * std::max(0.0, (-dx - dy) / (r * 1.5));
          p[0] = std::uint8_t(200 * light);
          p[1] = std::uint8_t((40 + 50 * k) * light);
          p[2] = std::uint8_t(60 * light);
        }
      }
    }
  }
  return image;
}

// The chunk types of a PNG file, in order.
std::vector<std::string> chunk_types(const std::vector<std::uint8_t>& png) {
  std::vector<std::string> types;
  std::size_t at = 8;
  while (at + 8 <= png.size()) {
    const std::size_t length = (std::size_t(png[at]) << 24) | (std::size_t(png[at + 1]) << 16) |
                               (std::size_t(png[at + 2]) << 8) | png[at + 3];
    types.emplace_back(reinterpret_cast<const char*>(&png[at + 4]), 4);
    at += 12 + length;
  }
  return types;
}

void expect_one_line_naming(const std::string& message, const std::string& path) {
  EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST(PngFile, RoundTripIsBitExact) {
  const fs::path d = fresh_dir("roundtrip");
  // An odd width, so that rows are not a multiple of 4 or 8 bytes.
  for (const auto& [w, h] : {std::pair{37, 23}, std::pair{1, 1}, std::pair{640, 360}}) {
    const Image image = random_image(w, h, unsigned(w * 1000 + h));
    const fs::path p = d / ("img_" + std::to_string(w) + ".png");
    write_png(p.string(), image);
    const Image back = read_png(p.string());
    EXPECT_EQ(back.width, w);
    EXPECT_EQ(back.height, h);
    EXPECT_TRUE(back.rgb == image.rgb) << w << "x" << h;
  }
  const Image frame = render_like_image(320, 180);
  write_png((d / "render.png").string(), frame);
  EXPECT_TRUE(read_png((d / "render.png").string()).rgb == frame.rgb);
  fs::remove_all(d);
}

TEST(PngFile, SameImageGivesSameBytes) {
  const fs::path d = fresh_dir("same");
  const Image image = render_like_image(200, 120);
  write_png((d / "a.png").string(), image);
  write_png((d / "b.png").string(), image);
  const std::vector<std::uint8_t> a = slurp(d / "a.png");
  EXPECT_FALSE(a.empty());
  EXPECT_TRUE(a == slurp(d / "b.png"));
  EXPECT_TRUE(a == encode_png(image));
  // Only the chunks the pixels need: no tIME, text or other chunk that could vary between runs.
  std::vector<std::string> types = chunk_types(a);
  types.erase(std::unique(types.begin(), types.end()), types.end());
  EXPECT_EQ(types, (std::vector<std::string>{"IHDR", "IDAT", "IEND"}));
  fs::remove_all(d);
}

TEST(PngFile, WriteReplacesTheFileWholeAndLeavesNoTemporary) {
  const fs::path d = fresh_dir("replace");
  const std::string p = (d / "x.png").string();
  write_png(p, random_image(8, 8, 1));
  const Image second = random_image(16, 4, 2);
  write_png(p, second);
  EXPECT_TRUE(read_png(p).rgb == second.rgb);
  EXPECT_EQ(entries_of(d), std::vector<std::string>{"x.png"});
  fs::remove_all(d);
}

TEST(PngFile, ErrorsAreOneLineNamingThePath) {
  const fs::path d = fresh_dir("errors");
  const Image image = random_image(4, 4, 3);
  const auto message_of = [](auto&& f) -> std::string {
    try {
      f();
    } catch (const RenderOutputError& e) {
      return e.what();
    }
    return "(no RenderOutputError)";
  };

  const std::string missing_folder = (d / "no" / "x.png").string();
  std::string m = message_of([&] { write_png(missing_folder, image); });
  expect_one_line_naming(m, missing_folder);
  EXPECT_NE(m.find("does not exist"), std::string::npos) << m;

  fs::create_directories(d / "folder.png");
  const std::string folder = (d / "folder.png").string();
  expect_one_line_naming(message_of([&] { write_png(folder, image); }), folder);

  const std::string bad_size = (d / "bad.png").string();
  expect_one_line_naming(message_of([&] { write_png(bad_size, Image{4, 4, std::vector<std::uint8_t>(10)}); }), bad_size);
  expect_one_line_naming(message_of([&] { write_png(bad_size, Image{0, 4, {}}); }), bad_size);

  const std::string absent = (d / "absent.png").string();
  expect_one_line_naming(message_of([&] { read_png(absent); }), absent);

  const std::string text = (d / "text.png").string();
  std::ofstream(text) << "not a png at all";
  m = message_of([&] { read_png(text); });
  expect_one_line_naming(m, text);
  EXPECT_NE(m.find("not a PNG"), std::string::npos) << m;

  // A file cut short inside its image data.
  const std::vector<std::uint8_t> whole = encode_png(random_image(64, 64, 4));
  const std::string truncated = (d / "truncated.png").string();
  std::ofstream(truncated, std::ios::binary).write(reinterpret_cast<const char*>(whole.data()), long(whole.size() / 2));
  expect_one_line_naming(message_of([&] { read_png(truncated); }), truncated);

  // Nothing was left behind by the failed writes.
  EXPECT_EQ(entries_of(d), (std::vector<std::string>{"folder.png", "text.png", "truncated.png"}));
  fs::remove_all(d);
}

// read_png takes PNGs made elsewhere (reference images): RGBA loses its alpha, grey becomes RGB.
TEST(PngFile, ReadsRgbaAndGreyAsRgb) {
  const fs::path d = fresh_dir("kinds");
  const int w = 5, h = 3;
  std::vector<std::uint8_t> rgba(w * h * 4), grey(w * h);
  for (int i = 0; i < w * h; ++i) {
    rgba[i * 4 + 0] = std::uint8_t(i * 10);
    rgba[i * 4 + 1] = std::uint8_t(i * 10 + 1);
    rgba[i * 4 + 2] = std::uint8_t(i * 10 + 2);
    rgba[i * 4 + 3] = std::uint8_t(i * 17);
    grey[i] = std::uint8_t(i * 16);
  }
  const auto write_simplified = [&](const fs::path& p, std::uint32_t format, const std::vector<std::uint8_t>& px) {
    png_image img{};
    img.version = PNG_IMAGE_VERSION;
    img.width = w;
    img.height = h;
    img.format = format;
    ASSERT_NE(png_image_write_to_file(&img, p.c_str(), 0, px.data(), 0, nullptr), 0) << img.message;
  };
  write_simplified(d / "rgba.png", PNG_FORMAT_RGBA, rgba);
  write_simplified(d / "grey.png", PNG_FORMAT_GRAY, grey);

  const Image from_rgba = read_png((d / "rgba.png").string());
  const Image from_grey = read_png((d / "grey.png").string());
  ASSERT_EQ(from_rgba.rgb.size(), std::size_t(w * h * 3));
  ASSERT_EQ(from_grey.rgb.size(), std::size_t(w * h * 3));
  for (int i = 0; i < w * h; ++i) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(from_rgba.rgb[i * 3 + c], rgba[i * 4 + c]) << "pixel " << i;
      EXPECT_EQ(from_grey.rgb[i * 3 + c], grey[i]) << "pixel " << i;
    }
  }
  fs::remove_all(d);
}

// The figure quoted in png_file.cpp; printed, not asserted (it depends on the machine).
TEST(PngFile, WriteTimeOf1280x720) {
  const fs::path d = fresh_dir("timing");
  const Image frame = render_like_image(1280, 720);
  const std::string p = (d / "frame.png").string();
  write_png(p, frame);  // warm the page cache and allocator
  std::vector<double> ms;
  for (int i = 0; i < 15; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    write_png(p, frame);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  // The same frame with libpng's defaults (zlib level 6, adaptive filters), timed alike, for scale.
  const fs::path baseline = d / "baseline.png";
  std::vector<double> baseline_ms;
  for (int i = 0; i < 5; ++i) {
    png_image img{};
    img.version = PNG_IMAGE_VERSION;
    img.width = 1280;
    img.height = 720;
    img.format = PNG_FORMAT_RGB;
    const auto t0 = std::chrono::steady_clock::now();
    std::FILE* f = std::fopen(baseline.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    const int ok = png_image_write_to_stdio(&img, f, 0, frame.rgb.data(), 0, nullptr);
    std::fclose(f);
    ASSERT_NE(ok, 0) << img.message;
    baseline_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  std::sort(baseline_ms.begin(), baseline_ms.end());
  std::printf("write_png 1280x720 (render-like): median %.1f ms, min %.1f ms, %zu bytes (raw %zu); "
              "libpng defaults: median %.1f ms, %zu bytes\n",
              ms[ms.size() / 2], ms.front(), std::size_t(fs::file_size(p)), frame.rgb.size(),
              baseline_ms[baseline_ms.size() / 2], std::size_t(fs::file_size(baseline)));
  EXPECT_TRUE(read_png(p).rgb == frame.rgb);
  EXPECT_TRUE(read_png(baseline.string()).rgb == frame.rgb);
  fs::remove_all(d);
}

}  // namespace
}  // namespace ftasim::render
