#include "render/frame.hpp"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkClipPolyData.h>
#include <vtkCutter.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkMath.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPlane.h>
#include <vtkPointData.h>
#include <vtkPointGaussianMapper.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnstructuredGrid.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string_view>
#include <vector>

namespace quicksand::render {
namespace {

namespace fs = std::filesystem;

bool is_pore_field(std::string_view field) {
  return field == "pore_pressure" || field == "partition" || field == "volumetric_strain";
}

std::string title_of(std::string_view field) {
  if (field == "pore_pressure") return "pore pressure (Pa)";
  if (field == "partition") return "partition (id)";
  if (field == "volumetric_strain") return "cell volumetric strain (1)";
  if (field == "coordination") return "coordination (contacts)";
  if (field == "velocity") return "|velocity| (m/s)";
  if (field == "radius") return "radius (m)";
  if (field == "angular_velocity") return "|angular velocity| (rad/s)";
  if (field == "torque") return "|torque| (N m)";
  if (field == "wall_contacts") return "wall contacts";
  return "|force| (N)";
}

// Sphere impostors: the splat is a disc of the grain's radius, shaded as a sphere seen head-on.
constexpr const char* kSphereSplat =
    "//VTK::Color::Impl\n"
    "float dist2 = dot(offsetVCVSOutput.xy, offsetVCVSOutput.xy);\n"
    "if (dist2 > 1.0) { discard; }\n"
    "float shade = sqrt(1.0 - dist2);\n"
    "ambientColor *= shade;\n"
    "diffuseColor *= shade;\n";

// Keeps the part of `data` above (or below) the plane x[axis] = origin.
vtkSmartPointer<vtkPolyData> keep_side(vtkPolyData* data, int axis, double origin, bool above) {
  vtkNew<vtkPlane> plane;
  double o[3] = {0, 0, 0}, n[3] = {0, 0, 0};
  o[axis] = origin;
  n[axis] = above ? 1.0 : -1.0;  // vtkClipPolyData keeps the side the normal points to
  plane->SetOrigin(o);
  plane->SetNormal(n);
  vtkNew<vtkClipPolyData> clip;
  clip->SetInputData(data);
  clip->SetClipFunction(plane);
  clip->Update();
  return clip->GetOutput();
}

// The pore cells cut by the plane x[axis] = origin: triangles carrying the cells' arrays (with
// triangles vtkCutter takes its fast path for linear cells, 3x faster on 90000 tetrahedra).
vtkSmartPointer<vtkPolyData> slice(vtkUnstructuredGrid* pores, int axis, double origin) {
  vtkNew<vtkPlane> plane;
  double o[3] = {0, 0, 0}, n[3] = {0, 0, 0};
  o[axis] = origin;
  n[axis] = 1.0;
  plane->SetOrigin(o);
  plane->SetNormal(n);
  vtkNew<vtkCutter> cut;
  cut->SetInputData(pores);
  cut->SetCutFunction(plane);
  cut->GenerateTrianglesOn();
  cut->Update();
  return cut->GetOutput();
}

// The strong force network in a slab: contacts whose contact point lies in `lo` <= x[axis] <= `hi`
// and x[across] >= `from`, with |force| at least `threshold` (unset: the mean of all contacts,
// which it is set to); a `magnitude` array.
vtkSmartPointer<vtkPolyData> force_chains(vtkPolyData* contacts, int axis, double lo, double hi,
                                          int across, double from, std::optional<double>& threshold) {
  vtkDataArray* force = contacts->GetCellData()->GetArray("force");
  vtkDataArray* point = contacts->GetCellData()->GetArray("contact_point");
  const vtkIdType n = contacts->GetNumberOfCells();
  std::vector<double> magnitude(static_cast<std::size_t>(n));
  double mean = 0.0;
  for (vtkIdType k = 0; k < n; ++k) {
    const double* f = force->GetTuple3(k);
    magnitude[k] = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    mean += magnitude[k] / static_cast<double>(n);
  }
  if (!threshold) threshold = mean;
  vtkNew<vtkPoints> ends;
  ends->SetDataTypeToDouble();
  vtkNew<vtkCellArray> lines;
  vtkNew<vtkDoubleArray> kept;
  kept->SetName("magnitude");
  for (vtkIdType k = 0; k < n; ++k) {
    const double* c = point->GetTuple3(k);
    if (magnitude[k] < *threshold || c[axis] < lo || c[axis] > hi || c[across] < from) continue;
    vtkIdType line[2];
    const vtkIdType* ids = nullptr;
    vtkIdType count = 0;
    contacts->GetCellPoints(k, count, ids);
    for (int e = 0; e < 2; ++e) line[e] = ends->InsertNextPoint(contacts->GetPoint(ids[e]));
    lines->InsertNextCell(2, line);
    kept->InsertNextValue(magnitude[k]);
  }
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->SetPoints(ends);
  out->SetLines(lines);
  out->GetCellData()->SetScalars(kept);
  return out;
}

vtkSmartPointer<vtkScalarBarActor> colour_bar(vtkLookupTable* lut, const std::string& title,
                                              bool horizontal, int font_size) {
  auto bar = vtkSmartPointer<vtkScalarBarActor>::New();
  bar->SetLookupTable(lut);
  bar->SetTitle(title.c_str());
  bar->SetNumberOfLabels(5);
  bar->SetLabelFormat("%.3g");
  bar->UnconstrainedFontSizeOn();
  for (vtkTextProperty* t : {bar->GetTitleTextProperty(), bar->GetLabelTextProperty()}) {
    t->SetColor(0, 0, 0);
    t->SetFontSize(font_size);
    t->ItalicOff();
    t->BoldOff();
    t->ShadowOff();
  }
  if (horizontal) {
    bar->SetOrientationToHorizontal();
    bar->SetPosition(0.15, 0.0);
    bar->SetPosition2(0.5, 0.09);
  } else {
    bar->SetPosition(0.8, 0.15);
    bar->SetPosition2(0.19, 0.7);
  }
  return bar;
}

// A lookup table for part ids: neighbouring ids get unrelated colours (golden-ratio hues).
vtkSmartPointer<vtkLookupTable> partition_colours(double max_id) {
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  const int n = std::max(1, std::min(1024, static_cast<int>(max_id) + 1));
  lut->SetNumberOfTableValues(n);
  lut->SetTableRange(0, n - 1);
  for (int k = 0; k < n; ++k) {
    double rgb[3];
    const double hue = std::fmod(0.618033988749895 * k, 1.0);
    vtkMath::HSVToRGB(hue, 0.55 + 0.35 * ((k * 7) % 3) / 2.0, 0.95, rgb, rgb + 1, rgb + 2);
    lut->SetTableValue(k, rgb[0], rgb[1], rgb[2]);
  }
  return lut;
}

// A field of one value (a single force chain, still water) gets a bar 1% either side of it, not
// [v, v + 1] in its units, which showed one chain of 6e-4 N on a bar up to 1 N.
void set_range(vtkLookupTable* lut, double lo, double hi) {
  const double spread = hi > lo ? 0.0 : (lo != 0.0 ? 0.01 * std::abs(lo) : 1e-9);
  lut->SetTableRange(lo - spread, hi + spread);
}

// The force chains' yellow-to-red ramp, apart from the fields' colours.
vtkSmartPointer<vtkLookupTable> ramp(double lo, double hi, double hue_from, double hue_to) {
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  set_range(lut, lo, hi);
  lut->SetHueRange(hue_from, hue_to);
  lut->SetNumberOfTableValues(256);
  lut->Build();
  return lut;
}

// A 256-entry table interpolated linearly between nine colours at eighths of the range.
using NineColours = double[9][3];
vtkSmartPointer<vtkLookupTable> table(const NineColours& colours, double lo, double hi) {
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  set_range(lut, lo, hi);
  lut->SetNumberOfTableValues(256);
  for (int k = 0; k < 256; ++k) {
    const double x = 8.0 * k / 255.0;
    const int i = std::min(7, static_cast<int>(x));
    const double f = x - i;
    lut->SetTableValue(k, (1 - f) * colours[i][0] + f * colours[i + 1][0],
                       (1 - f) * colours[i][1] + f * colours[i + 1][1],
                       (1 - f) * colours[i][2] + f * colours[i + 1][2], 1.0);
  }
  return lut;
}

// viridis (matplotlib's): its lightness rises evenly from dark purple to yellow, so equal steps
// of the field look equal, unlike a rainbow's bands. For magnitudes.
constexpr NineColours kViridis = {
    {0.267004, 0.004874, 0.329415}, {0.282623, 0.140926, 0.457517}, {0.229739, 0.322361, 0.545706},
    {0.172719, 0.448791, 0.557885}, {0.127568, 0.566949, 0.550556}, {0.157851, 0.683765, 0.501686},
    {0.369214, 0.788888, 0.382914}, {0.678489, 0.863742, 0.189503}, {0.993248, 0.906157, 0.143936}};
// Moreland's cool-warm (ParaView's default map; K. Moreland, "Diverging Color Maps for Scientific
// Visualization", 2009): blue and red of equal lightness either side of a light grey, for
// quantities with a meaningful centre (suction against compression, dilation against compaction).
constexpr NineColours kCoolWarm = {
    {59 / 255.0, 76 / 255.0, 192 / 255.0},   {98 / 255.0, 130 / 255.0, 234 / 255.0},
    {141 / 255.0, 176 / 255.0, 254 / 255.0}, {184 / 255.0, 208 / 255.0, 249 / 255.0},
    {221 / 255.0, 221 / 255.0, 221 / 255.0}, {245 / 255.0, 196 / 255.0, 173 / 255.0},
    {244 / 255.0, 154 / 255.0, 123 / 255.0}, {222 / 255.0, 96 / 255.0, 77 / 255.0},
    {180 / 255.0, 4 / 255.0, 38 / 255.0}};

}  // namespace

bool is_signed_field(std::string_view field) { return field == "pore_pressure" || field == "volumetric_strain"; }

vtkSmartPointer<vtkLookupTable> field_colours(const std::string& field, const std::string& colourmap,
                                              const std::optional<std::array<double, 2>>& fixed,
                                              double lo, double hi, double mean) {
  const bool cool_warm = colourmap == "cool-warm" || (colourmap == "auto" && is_signed_field(field));
  if (fixed) return table(cool_warm ? kCoolWarm : kViridis, (*fixed)[0], (*fixed)[1]);
  if (!cool_warm) return table(kViridis, lo, hi);
  const double centre = lo < 0.0 && hi > 0.0 ? 0.0 : mean;
  const double half = std::max(hi - centre, centre - lo);
  return table(kCoolWarm, centre - half, centre + half);
}

namespace {

// The mean of a scalar array, or of a vector array's magnitudes (what its colours show).
double mean_of(vtkDataArray* a) {
  double sum = 0.0;
  for (vtkIdType k = 0; k < a->GetNumberOfTuples(); ++k) {
    double s = 0.0;
    for (int c = 0; c < a->GetNumberOfComponents(); ++c) s += a->GetComponent(k, c) * a->GetComponent(k, c);
    sum += a->GetNumberOfComponents() == 1 ? a->GetComponent(k, 0) : std::sqrt(s);
  }
  return a->GetNumberOfTuples() ? sum / static_cast<double>(a->GetNumberOfTuples()) : 0.0;
}

double magnitude_range_max(vtkDataArray* a) {
  double hi = 0.0;
  for (vtkIdType k = 0; k < a->GetNumberOfTuples(); ++k) {
    const double* t = a->GetTuple(k);
    double s = 0.0;
    for (int c = 0; c < a->GetNumberOfComponents(); ++c) s += t[c] * t[c];
    hi = std::max(hi, std::sqrt(s));
  }
  return hi;
}


// Where the frame looks: the box's bounds, the cut (clip_axis, -1 for none), the axis the camera
// looks along (from its high side), the view's up and horizontal axes.
struct View {
  double bounds[6];
  int cut, look, up, across;
  double cut_at;  // fraction of the box along the cut axis
  double middle(int a) const { return 0.5 * (bounds[2 * a] + bounds[2 * a + 1]); }
  double cut_plane() const { return bounds[2 * cut] + cut_at * (bounds[2 * cut + 1] - bounds[2 * cut]); }
};

View view_of(const SnapshotData& snap, const FrameOptions& options) {
  View v;
  snap.walls->GetBounds(v.bounds);
  v.cut = options.clip_axis;
  v.cut_at = options.cut_at;
  v.look = v.cut >= 0 ? v.cut : 1;
  v.up = v.look == 2 ? 1 : 2;
  v.across = 3 - v.look - v.up;
  return v;
}

// The arrays the frame reads, each checked before anything is drawn.
void require_arrays(const SnapshotData& snap, const std::string& field) {
  const bool pore_field = is_pore_field(field);
  if (pore_field && !snap.pores)
    throw RunReadError(snap.vtm.string() + ": no pores block (a dry run): cannot colour by '" +
                       field + "'; expected a run with [pore_water]");
  require_point_array(snap.grains, "radius", snap.grains_file);
  if (!pore_field) require_point_array(snap.grains, field.c_str(), snap.grains_file);
  require_cell_array(snap.contacts, "force", snap.contacts_file);
  require_cell_array(snap.contacts, "contact_point", snap.contacts_file);
  if (snap.pores) require_cell_array(snap.pores, pore_field ? field.c_str() : "partition", snap.pores_file);
}

// Grains as shaded spheres: with a cut, those below the cut plane in one half of the view, so
// that the cut face shows the inside of the packing. A grain field colours them (its colours go
// to `field_lut`); with a pore field they stay grey. The grains drawn go to `grains`.
vtkSmartPointer<vtkActor> grain_actor(const SnapshotData& snap, const View& v, const FrameOptions& options,
                                      vtkSmartPointer<vtkLookupTable>& field_lut,
                                      vtkSmartPointer<vtkPolyData>& grains) {
  grains = snap.grains;
  if (v.cut >= 0)
    grains = keep_side(keep_side(snap.grains, v.cut, v.cut_plane(), false), v.across, v.middle(v.across), false);
  vtkNew<vtkPointGaussianMapper> mapper;
  mapper->SetInputData(grains);
  mapper->SetScaleArray("radius");
  mapper->SetScaleFactor(1.0);
  mapper->SetSplatShaderCode(kSphereSplat);
  mapper->EmissiveOff();
  mapper->SetTriangleScale(1.0f);  // the splat is a disc of the radius: no fragments to discard around it
  const std::string& field = options.field;
  if (is_pore_field(field)) {
    mapper->ScalarVisibilityOff();
  } else {
    vtkDataArray* a = snap.grains->GetPointData()->GetArray(field.c_str());
    const double hi = a->GetNumberOfComponents() == 1 ? a->GetRange(0)[1] : magnitude_range_max(a);
    // A grain field is a magnitude or a count: its range starts at 0.
    field_lut = field_colours(field, options.colourmap, options.range, 0.0, hi, mean_of(a));
    if (a->GetNumberOfComponents() > 1) field_lut->SetVectorModeToMagnitude();
    mapper->SetLookupTable(field_lut);
    mapper->SetScalarModeToUsePointFieldData();
    mapper->SelectColorArray(field.c_str());
    mapper->UseLookupTableScalarRangeOn();
    mapper->ScalarVisibilityOn();
  }
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(0.75, 0.75, 0.72);
  return actor;
}

// The pore cells sliced on the cut plane, in the other half of the view, coloured by the pore
// field (its colours go to `field_lut`) or else by partition.
vtkSmartPointer<vtkActor> pore_slice_actor(const SnapshotData& snap, const View& v, const FrameOptions& options,
                                           vtkSmartPointer<vtkLookupTable>& field_lut) {
  const std::string& field = options.field;
  const char* cell_field = is_pore_field(field) ? field.c_str() : "partition";
  const auto half = keep_side(slice(snap.pores, v.cut, v.cut_plane()), v.across, v.middle(v.across), true);
  vtkDataArray* values = snap.pores->GetCellData()->GetArray(cell_field);
  const double* range = values->GetRange(0);
  const auto lut = field == "partition" || !is_pore_field(field)
                       ? partition_colours(range[1])
                       : field_colours(field, options.colourmap, options.range, range[0], range[1], mean_of(values));
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(half);
  mapper->SetLookupTable(lut);
  mapper->SetScalarModeToUseCellFieldData();
  mapper->SelectColorArray(cell_field);
  mapper->UseLookupTableScalarRangeOn();
  mapper->ScalarVisibilityOn();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  if (is_pore_field(field)) field_lut = lut;
  return actor;
}

// In front of the slice, the strong force chains of a slab two grain diameters deep, with their
// colour bar on the overlay; nothing when the slab holds no chain. Returns the threshold used.
double add_force_chains(const SnapshotData& snap, const View& v, const FrameOptions& options, int font,
                        vtkRenderer* renderer, vtkRenderer* overlay) {
  std::optional<double> threshold = options.chain_threshold;
  const double r_max = snap.grains->GetPointData()->GetArray("radius")->GetRange(0)[1];
  const auto chains = force_chains(snap.contacts, v.cut, v.cut_plane(), v.cut_plane() + 4.0 * r_max,
                                   v.across, v.middle(v.across), threshold);
  if (chains->GetNumberOfCells() == 0) return *threshold;
  const double* range = chains->GetCellData()->GetScalars()->GetRange(0);
  auto lut = ramp(range[0], range[1], 0.15, 0.0);
  lut->SetSaturationRange(0.3, 1.0);
  lut->SetValueRange(0.5, 0.15);
  lut->Build();
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(chains);
  mapper->SetLookupTable(lut);
  mapper->UseLookupTableScalarRangeOn();
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetLineWidth(std::max(2.0, options.height / 250.0));
  renderer->AddActor(actor);
  overlay->AddActor2D(colour_bar(lut, "force chains: contact |force| (N)", true, font));
  return *threshold;
}

// The six walls' edges in grey: the box the grains are held in (a loose cloud stands off them).
vtkSmartPointer<vtkActor> wall_actor(const SnapshotData& snap) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(snap.walls);
  mapper->ScalarVisibilityOff();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetRepresentationToWireframe();
  actor->GetProperty()->SetColor(0.35, 0.35, 0.35);
  actor->GetProperty()->LightingOff();
  return actor;
}

// The time, axial strain and step in the top left corner.
void add_caption(const SnapshotData& snap, const FrameOptions& options, int font, vtkRenderer* overlay) {
  char corner[160];
  std::snprintf(corner, sizeof corner, "t = %.4g s   axial strain = %.4g   step %lld", snap.time,
                snap.axial_strain, snap.step);
  vtkNew<vtkTextActor> text;
  text->SetInput(corner);
  text->GetTextProperty()->SetColor(0, 0, 0);
  text->GetTextProperty()->SetFontSize(font);
  text->SetDisplayPosition(10, options.height - 10 - font);
  overlay->AddActor2D(text);
}

// A parallel projection along the view's axis that fits the box in the renderer's viewport.
void place_camera(const View& v, const FrameOptions& options, vtkRenderer* renderer) {
  vtkCamera* camera = renderer->GetActiveCamera();
  double focus[3], eye[3], view_up[3] = {0, 0, 0};
  for (int a = 0; a < 3; ++a) focus[a] = eye[a] = v.middle(a);
  eye[v.look] += 4.0 * (v.bounds[2 * v.look + 1] - v.bounds[2 * v.look]);
  view_up[v.up] = 1.0;
  camera->SetFocalPoint(focus);
  camera->SetPosition(eye);
  camera->SetViewUp(view_up);
  camera->ParallelProjectionOn();
  renderer->ResetCamera(v.bounds);
  const double aspect = 0.8 * options.width / (0.86 * options.height);
  camera->SetParallelScale(0.55 * std::max(v.bounds[2 * v.up + 1] - v.bounds[2 * v.up],
                                           (v.bounds[2 * v.across + 1] - v.bounds[2 * v.across]) / aspect));
}

}  // namespace

void write_png(vtkRenderWindow* window, const fs::path& png) {
  vtkNew<vtkWindowToImageFilter> image;
  image->SetInput(window);
  image->ReadFrontBufferOff();
  image->Update();
  const fs::path temporary = png.string() + ".partial";
  vtkNew<vtkPNGWriter> writer;
  writer->SetInputConnection(image->GetOutputPort());
  writer->SetFileName(temporary.c_str());
  writer->Write();
  if (writer->GetErrorCode() != 0 || !fs::exists(temporary))
    throw std::runtime_error(temporary.string() + ": cannot write the PNG file");
  fs::rename(temporary, png);
}

vtkSmartPointer<vtkRenderWindow> offscreen_window(void* display) {
  auto window = vtkSmartPointer<vtkRenderWindow>::New();
  window->SetDisplayId(display);
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);  // identical pixels from run to run (the regression test)
  return window;
}

FrameLayers compose_frame(const SnapshotData& snap, const FrameOptions& options) {
  require_arrays(snap, options.field);
  const View view = view_of(snap, options);
  // The sample in the left 80% of the frame, over a white backdrop that holds the colour bars
  // and the text (a layer above 0 does not clear its background).
  vtkNew<vtkRenderer> renderer, overlay;
  overlay->SetBackground(1, 1, 1);
  renderer->SetLayer(1);
  renderer->SetViewport(0.0, 0.08, 0.8, 0.94);
  const int font = std::max(11, options.height / 45);  // pixels

  vtkSmartPointer<vtkLookupTable> field_lut;
  vtkSmartPointer<vtkPolyData> grains_shown;
  double chain_threshold = 0.0;
  renderer->AddActor(grain_actor(snap, view, options, field_lut, grains_shown));
  renderer->AddActor(wall_actor(snap));
  if (view.cut >= 0) {
    if (snap.pores) renderer->AddActor(pore_slice_actor(snap, view, options, field_lut));
    chain_threshold = add_force_chains(snap, view, options, font, renderer, overlay);
  }
  if (field_lut) overlay->AddActor2D(colour_bar(field_lut, title_of(options.field), false, font));
  add_caption(snap, options, font, overlay);
  place_camera(view, options, renderer);
  std::array<double, 2> field_range{};
  if (field_lut && options.field != "partition") {
    const double* r = field_lut->GetTableRange();
    field_range = {r[0], r[1]};
  }
  return {renderer, overlay, grains_shown, field_range, chain_threshold};
}

void attach(const FrameLayers& layers, vtkRenderWindow* window) {
  window->SetNumberOfLayers(2);
  window->AddRenderer(layers.sample);
  window->AddRenderer(layers.overlay);
}

void detach(const FrameLayers& layers, vtkRenderWindow* window) {
  window->RemoveRenderer(layers.overlay);
  window->RemoveRenderer(layers.sample);
}

void render_frame(const SnapshotData& snap, const FrameOptions& options, vtkRenderWindow* window,
                  const fs::path& png) {
  const FrameLayers layers = compose_frame(snap, options);
  window->SetSize(options.width, options.height);
  attach(layers, window);
  window->Render();
  write_png(window, png);
  detach(layers, window);
}

}  // namespace quicksand::render
