// `quicksand render` end to end on a run made here from tests/data/tiny_pore.toml (2000 grains
// with pore water, 200 steps): a frame against the stored baseline, and bad input (missing run
// directory, missing array, corrupt file, no X display) refused with a message naming the file
// and what was expected, never a crash.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vtkImageData.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "render/frame.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path kData = QUICKSAND_TEST_DATA;
// One scratch folder per process: CTest runs each test of this file as its own process, in
// parallel.
const fs::path kScratch = fs::temp_directory_path() / ("quicksand-render-" + std::to_string(getpid()));
const fs::path kRun = kScratch / "run";
const fs::path kBaseline = kData / "render_partition_320x240.png";

struct Result {
  int status;
  std::string err;
};

Result quicksand(const std::string& args, const std::string& env = "") {
  const fs::path err = kScratch / "stderr.txt";
  const std::string command = env + " " + QUICKSAND_BIN + " " + args + " > /dev/null 2> " + err.string();
  const int raw = std::system(command.c_str());
  std::ifstream in(err);
  std::ostringstream text;
  text << in.rdbuf();
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, text.str()};
}

class Render : public ::testing::Test {
 protected:
  // A failed assertion in SetUpTestSuite would make GoogleTest skip every test, which CTest counts
  // as passing: keep what went wrong and fail each test with it instead.
  static void SetUpTestSuite() {
    fs::remove_all(kScratch);
    fs::create_directories(kScratch);
    const Result r = quicksand("-j 1 run " + (kData / "tiny_pore.toml").string() + " -o " +
                               kRun.string() + " --overwrite");
    setup_error_ = r.status == 0 ? "" : "the run to render exited " + std::to_string(r.status) + ": " + r.err;
  }
  void SetUp() override { ASSERT_TRUE(setup_error_.empty()) << setup_error_; }
  static inline std::string setup_error_;
  static void TearDownTestSuite() { fs::remove_all(kScratch); }
  // A copy of the run to damage.
  static fs::path copy_of_run(const std::string& name) {
    const fs::path copy = kScratch / name;
    fs::copy(kRun, copy, fs::copy_options::recursive);
    return copy;
  }
};

vtkSmartPointer<vtkImageData> read_png(const fs::path& file) {
  vtkNew<vtkPNGReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  return reader->GetOutput();
}

TEST_F(Render, FrameMatchesTheBaseline) {
  const fs::path out = kScratch / "frames";
  const Result r = quicksand("render " + kRun.string() + " --field partition --size 320x240 --clip y -o " +
                             out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const fs::path frame = out / "partition_step_0000000200.png";
  ASSERT_TRUE(fs::exists(frame));
  const auto got = read_png(frame), want = read_png(kBaseline);
  int a[3], b[3];
  got->GetDimensions(a);
  want->GetDimensions(b);
  ASSERT_EQ(a[0], b[0]);
  ASSERT_EQ(a[1], b[1]);
  ASSERT_EQ(got->GetNumberOfScalarComponents(), want->GetNumberOfScalarComponents());
  // Tolerance: the mean absolute difference over every pixel and channel at most 2 of 255. The
  // same Mesa llvmpipe gives identical pixels; this leaves room for another Mesa's rounding and
  // antialiasing of edges, and fails on a missing or moved layer (each is > 10).
  auto* p = static_cast<unsigned char*>(got->GetScalarPointer());
  auto* q = static_cast<unsigned char*>(want->GetScalarPointer());
  const std::size_t n = static_cast<std::size_t>(a[0]) * a[1] * got->GetNumberOfScalarComponents();
  double sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) sum += std::abs(int(p[k]) - int(q[k]));
  EXPECT_LE(sum / static_cast<double>(n), 2.0) << "against " << kBaseline;
}

TEST_F(Render, MissingRunDirectoryIsNamed) {
  const Result r = quicksand("render /nonexistent/run -o " + (kScratch / "x").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/nonexistent/run: not a directory"), std::string::npos) << r.err;
}

TEST_F(Render, MissingArrayIsNamed) {
  const fs::path run = copy_of_run("no-radius");
  const fs::path grains = run / "snapshots" / "step_0000000200" / "grains.vtp";
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(grains.c_str());
  reader->Update();
  reader->GetOutput()->GetPointData()->RemoveArray("radius");
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetInputData(reader->GetOutput());
  writer->SetFileName(grains.c_str());
  writer->SetDataModeToBinary();  // as the export writes: appended data breaks with current expat
  writer->Write();
  const Result r = quicksand("render " + run.string() + " -o " + (run / "frames").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(grains.string() + ": missing point array 'radius'"), std::string::npos) << r.err;
}

TEST_F(Render, CorruptFileIsNamed) {
  const fs::path run = copy_of_run("corrupt");
  const fs::path contacts = run / "snapshots" / "step_0000000200" / "contacts.vtp";
  std::ofstream(contacts) << "<VTKFile type=\"PolyData\"> truncated";
  const Result r = quicksand("render " + run.string() + " -o " + (run / "frames").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(contacts.string() + ": not a readable VTK XML file"), std::string::npos) << r.err;
}

TEST_F(Render, NoDisplayAndNoXvfbIsAClearError) {
  const Result r = quicksand("render " + kRun.string() + " -o " + (kScratch / "x").string(), "env -u DISPLAY PATH=/nonexistent");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("no X display"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("xvfb-run"), std::string::npos) << r.err;
}

}  // namespace

// The colour maps (`render --colormap`, docs/commands.md): perceptual, and centred where a signed
// field's meaning changes.
namespace colours {

// CIE L* of an sRGB colour (D65): what "equally light" means for the maps.
double lightness(const double rgb[3]) {
  auto linear = [](double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); };
  const double y = 0.2126 * linear(rgb[0]) + 0.7152 * linear(rgb[1]) + 0.0722 * linear(rgb[2]);
  return y > 216.0 / 24389.0 ? 116.0 * std::cbrt(y) - 16.0 : y * 24389.0 / 27.0;
}

std::array<double, 3> colour(vtkLookupTable* lut, double value) {
  std::array<double, 3> rgb{};
  lut->GetColor(value, rgb.data());
  return rgb;
}

bool near(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  for (int c = 0; c < 3; ++c)
    if (std::abs(a[c] - b[c]) > 1.0 / 255.0) return false;
  return true;
}

}  // namespace colours

TEST(ColourMaps, SignedFieldsAreDivergingAboutTheirCentre) {
  using quicksand::render::field_colours;
  const std::array<double, 3> grey{221 / 255.0, 221 / 255.0, 221 / 255.0}, blue{59 / 255.0, 76 / 255.0, 192 / 255.0},
      red{180 / 255.0, 4 / 255.0, 38 / 255.0};
  // Pore pressure all above 0 (a liquefying sample): centred on its mean, as wide as the larger side.
  auto lut = field_colours("pore_pressure", "auto", std::nullopt, 1000.0, 5000.0, 4000.0);
  EXPECT_EQ(lut->GetTableRange()[0], 1000.0);
  EXPECT_EQ(lut->GetTableRange()[1], 7000.0);
  EXPECT_TRUE(colours::near(colours::colour(lut, 4000.0), grey));
  EXPECT_TRUE(colours::near(colours::colour(lut, 1000.0), blue));
  // Strains either side of 0: centred on 0.
  lut = field_colours("volumetric_strain", "auto", std::nullopt, -2e-3, 1e-3, -1e-4);
  EXPECT_EQ(lut->GetTableRange()[0], -2e-3);
  EXPECT_EQ(lut->GetTableRange()[1], 2e-3);
  EXPECT_TRUE(colours::near(colours::colour(lut, 0.0), grey));
  EXPECT_TRUE(colours::near(colours::colour(lut, 2e-3), red));
  // Magnitudes: viridis over the data, from dark purple.
  lut = field_colours("coordination", "auto", std::nullopt, 0.0, 8.0, 4.0);
  EXPECT_EQ(lut->GetTableRange()[1], 8.0);
  EXPECT_TRUE(colours::near(colours::colour(lut, 0.0), {0.267004, 0.004874, 0.329415}));
  // Asked for: the map named, over a fixed range exactly.
  lut = field_colours("pore_pressure", "viridis", std::nullopt, 1000.0, 5000.0, 4000.0);
  EXPECT_EQ(lut->GetTableRange()[0], 1000.0);
  EXPECT_EQ(lut->GetTableRange()[1], 5000.0);
  lut = field_colours("velocity", "cool-warm", std::array{-1.0, 3.0}, 0.0, 9.0, 1.0);
  EXPECT_EQ(lut->GetTableRange()[0], -1.0);
  EXPECT_TRUE(colours::near(colours::colour(lut, 1.0), grey));
}

TEST(ColourMaps, LightnessDoesNotInventFeatures) {
  using quicksand::render::field_colours;
  // viridis: L* rises along its 256 entries (no band looks like an edge); cool-warm: L* rises to
  // the centre and falls after it, its two ends within 5 of each other (equal deviations, equally
  // deep). The table holds 8-bit colours: a step may hold or dip by their rounding (0.1 in L*),
  // every 8 steps must move.
  auto viridis = field_colours("coordination", "viridis", std::nullopt, 0.0, 255.0, 0.0);
  auto cool_warm = field_colours("volumetric_strain", "cool-warm", std::array{0.0, 255.0}, 0.0, 255.0, 0.0);
  ASSERT_EQ(viridis->GetNumberOfTableValues(), 256);
  ASSERT_EQ(cool_warm->GetNumberOfTableValues(), 256);
  auto l = [](vtkLookupTable* lut, int k) { return colours::lightness(lut->GetTableValue(k)); };
  constexpr double kRounding = 0.1;
  for (int k = 1; k < 256; ++k) {
    EXPECT_GT(l(viridis, k), l(viridis, k - 1) - kRounding) << k;
    if (k >= 8) {
      EXPECT_GT(l(viridis, k), l(viridis, k - 8)) << k;
    }
    if (k <= 127) {
      EXPECT_GT(l(cool_warm, k), l(cool_warm, k - 1) - kRounding) << k;
    }
    if (k >= 8 && k <= 127) {
      EXPECT_GT(l(cool_warm, k), l(cool_warm, k - 8)) << k;
    }
    if (k > 128) {
      EXPECT_LT(l(cool_warm, k), l(cool_warm, k - 1) + kRounding) << k;
    }
    if (k >= 136) {
      EXPECT_LT(l(cool_warm, k), l(cool_warm, k - 8)) << k;
    }
  }
  EXPECT_NEAR(l(cool_warm, 0), l(cool_warm, 255), 5.0);
}
