// SPDX-License-Identifier: BSD-3-Clause
// GPU benchmark of the engine alone (no VTK): a tetrahedralized wavelet
// (VTK's vtkRTAnalyticSource with its default parameters) rendered from
// rotating viewpoints by the CUDA backend, per-stage device times from its
// cudaEvent timers, and the OpenMP backend on the same frames for the ratio.
//
//   bench_gpu [--extents 32,64] [--res 1024] [--frames 12] [--cpu-frames 3]
//             [--budgets 0,16384] [--hires 4096] [--out results.md]
//             [--image first.ppm] [--main cuda|openmp|host] [--bytes 0|1]
//             [--nodes N] [--sampled N] [--zoom Z] [--mesh-budgets 0,8192]
//             [--cpu-target AVX2] [--tile N] [--scene DIR]
//
// --nodes N renders with an N-node colour map (a smooth preset's, see
// scenes::denseColorMap) instead of the 5-node one: what the node count costs.
// --sampled N integrates with N samples a cell (Integration::Sampled, the
// paper's method) instead of exactly.
// --zoom Z narrows the view angle as vtkCamera::Zoom(Z) does: Z < 1 shows
// the volume far (most tetrahedra smaller than a pixel), Z > 1 close.
// --cpu-target NAME runs the CPU backend's vector kernels on that Highway
// target (AVX2, AVX3, ...) instead of the widest this CPU has: what the
// vector width does to the OpenMP backend's scaling with threads.
// --tile N gives the CPU backend N-pixel tiles (RenderOptions::tileSize)
// instead of its default.
// --scene DIR renders, instead of the wavelets, the scene that
// cellproj_bench_vtk --export wrote to DIR (the brain, say): its mesh, its
// colour map and its cameras as engine.txt there gives them, the frames
// going round its rotated cameras.
// --bytes 1 adds, for each mesh at the first budget, the frames as the VTK
// mapper asks for them (RenderOptions::bytes: the device converts the image
// to 8-bit RGBA and only that comes back; "bytes" beside the image size).
// --mesh-budgets A,B,... renders each mesh at each RenderOptions::meshBudget
// (MiB; 0: the default, what the card has free): below the mesh, its
// tetrahedra stream through the device ("sweeps" of them a frame, "sent MiB"
// of them). Each later budget's first image is compared with the first's
// ("vs first").
//
// Extent E gives (2E)^3 cubes, each split into 5 tetrahedra (the split
// alternates with the cube's parity so faces match): E = 32 -> 1,310,720
// tetrahedra, E = 64 -> 10,485,760. Budgets are in MiB (0: the default, a quarter of the card).
#include "Scenes.h"
#include "cellproj/Backend.h"
#include "cpu/RecordColors.h" // useRecordColorTarget
#include "cuda/HostExec.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace
{
using namespace cellproj;

// The mesh a run renders, and how each frame sees it: the wavelet on its
// orbit, or a scene that cellproj_bench_vtk --export wrote (--scene), with
// its colour map and cameras.
struct BenchMesh
{
  std::vector<Vertex> vertices;
  std::vector<Tetrahedron> tetrahedra;
  double bounds[6] = {0, -1, 0, -1, 0, -1};
  int extent = 0;    // the wavelet's; its frames orbit it
  ColorMap colorMap; // a scene's (empty: the wavelet's)
  struct Camera
  {
    double position[3], focal[3], up[3], angle, clip[2];
  };
  std::vector<Camera> cameras; // a scene's: its first frame, then the rotated ones
  // With its bounds, as the mapper gives them (a frame would scan the
  // vertices for them otherwise).
  Mesh view() const
  {
    Mesh m;
    for (int i = 0; i < 6; ++i)
      m.bounds[i] = bounds[i];
    m.vertices = vertices.data();
    m.numVertices = static_cast<int64_t>(vertices.size());
    m.tetrahedra = tetrahedra.data();
    m.numTetrahedra = static_cast<int64_t>(tetrahedra.size());
    return m;
  }
  View frameView(int res, int f, int frames, double zoom) const;
};

// vtkRTAnalyticSource: Maximum 255, Center 0, StandardDeviation 0.5,
// XFreq 60, YFreq 30, ZFreq 40, XMag 10, YMag 18, ZMag 5; coordinates are
// scaled by the whole extent's width.
double rtAnalytic(int i, int j, int k, int e)
{
  const double w = 2.0 * e;
  const double x = -i / w, y = -j / w, z = -k / w;
  const double sum = x * x + y * y + z * z;
  return 255.0 * std::exp(-sum / (2 * 0.5 * 0.5)) + 10 * std::sin(60 * x) + 18 * std::sin(30 * y) +
    5 * std::cos(40 * z);
}

BenchMesh makeWavelet(int e)
{
  BenchMesh w;
  w.extent = e;
  for (int i = 0; i < 3; ++i)
    w.bounds[2 * i] = -e, w.bounds[2 * i + 1] = e;
  const int p = 2 * e + 1;
  w.vertices.reserve(static_cast<size_t>(p) * p * p);
  for (int k = -e; k <= e; ++k)
    for (int j = -e; j <= e; ++j)
      for (int i = -e; i <= e; ++i)
        w.vertices.push_back({static_cast<float>(i), static_cast<float>(j), static_cast<float>(k),
          static_cast<float>(rtAnalytic(i, j, k, e))});
  auto id = [p, e](int i, int j, int k) { return ((k + e) * p + (j + e)) * p + (i + e); };
  // Corners c = dx + 2 dy + 4 dz. Even cubes keep corners 1, 2, 4, 7 as the
  // middle tetrahedron; odd ones 0, 3, 5, 6, so shared faces split alike.
  const int even[5][4] = {{0, 1, 2, 4}, {3, 2, 1, 7}, {5, 4, 7, 1}, {6, 7, 4, 2}, {1, 2, 4, 7}};
  const int odd[5][4] = {{1, 0, 5, 3}, {2, 3, 6, 0}, {4, 6, 5, 0}, {7, 5, 6, 3}, {0, 3, 5, 6}};
  w.tetrahedra.reserve(static_cast<size_t>(8) * e * e * e * 5);
  for (int k = -e; k < e; ++k)
    for (int j = -e; j < e; ++j)
      for (int i = -e; i < e; ++i)
      {
        int c[8];
        for (int n = 0; n < 8; ++n)
          c[n] = id(i + (n & 1), j + ((n >> 1) & 1), k + ((n >> 2) & 1));
        const auto& split = ((i + j + k) & 1) ? odd : even;
        for (const auto& t : split)
          w.tetrahedra.push_back({{c[t[0]], c[t[1]], c[t[2]], c[t[3]]}});
      }
  return w;
}

// Cool to warm over the wavelet's range, opacity rising with the scalar.
ColorMap waveletColorMap()
{
  ColorMap cm;
  cm.nodes = {{37.0, 0.23f, 0.30f, 0.75f, 0.0f}, {97.0, 0.55f, 0.69f, 0.99f, 0.01f},
    {157.0, 0.87f, 0.87f, 0.87f, 0.03f}, {217.0, 0.96f, 0.60f, 0.48f, 0.06f},
    {277.0, 0.71f, 0.02f, 0.15f, 0.10f}};
  return cm;
}

// A camera on a circle around the volume, looking at its centre, far enough
// for the bounding sphere to fit a 30 degree view (as ParaView's reset).
View orbitView(int width, int height, int e, double azimuthDeg, double zoom)
{
  View v;
  v.width = width;
  v.height = height;
  const double r = std::sqrt(3.0) * e, d = r / std::sin(15.0 * M_PI / 180.0);
  const double az = azimuthDeg * M_PI / 180.0, el = 20.0 * M_PI / 180.0;
  const double eye[3] = {
    d * std::cos(el) * std::sin(az), d * std::sin(el), d * std::cos(el) * std::cos(az)};
  const double target[3] = {0, 0, 0}, up[3] = {0, 1, 0};
  scenes::lookAt(v, eye, target, up);
  const double fovy = 2.0 * std::atan(std::tan(15.0 * M_PI / 180.0) / zoom) * 180.0 / M_PI;
  scenes::perspective(v, fovy, d - 2 * r > 0.1 ? d - 2 * r : 0.1, d + 2 * r);
  return v;
}

// Frame f of frames: a point of the orbit, or the scene's rotated cameras
// in turn (its first, when it has no other), as vtkCamera sets up the view
// (a vertical view angle, the camera's clipping range); zoom narrows the
// angle as vtkCamera::Zoom does.
View BenchMesh::frameView(int res, int f, int frames, double zoom) const
{
  if (cameras.empty())
    return orbitView(res, res, extent, 360.0 * f / frames + 7.0, zoom);
  const size_t rotated = cameras.size() - 1;
  const Camera& c = rotated ? cameras[1 + static_cast<size_t>(f) % rotated] : cameras[0];
  View v;
  v.width = v.height = res;
  scenes::lookAt(v, c.position, c.focal, c.up);
  const double fovy = 2.0 * std::atan(std::tan(c.angle * M_PI / 360.0) / zoom) * 180.0 / M_PI;
  scenes::perspective(v, fovy, c.clip[0], c.clip[1]);
  return v;
}

// A scene directory of cellproj_bench_vtk --export: points.f32 and
// scalars.f32 (a scalar a point), tets.u32, and engine.txt (the colour map's
// nodes, then the cameras with their clipping ranges). Exits with a message
// on anything it cannot read.
BenchMesh loadScene(const std::string& dir)
{
  auto fail = [&](const std::string& why) {
    std::cerr << "--scene " << dir << ": " << why << "\n";
    std::exit(2);
  };
  auto raw = [&](const std::string& name, size_t unit) {
    std::ifstream f(dir + "/" + name, std::ios::binary | std::ios::ate);
    if (!f)
      fail("no " + name);
    const size_t bytes = static_cast<size_t>(f.tellg());
    if (bytes % unit)
      fail(name + " is not a whole number of entries");
    std::vector<char> data(bytes);
    f.seekg(0);
    f.read(data.data(), static_cast<std::streamsize>(bytes));
    return data;
  };
  const std::vector<char> pts = raw("points.f32", 12), val = raw("scalars.f32", 4),
                          ids = raw("tets.u32", 16);
  const size_t np = pts.size() / 12;
  if (val.size() / 4 != np)
    fail("points.f32 and scalars.f32 hold different counts");
  BenchMesh m;
  m.vertices.resize(np);
  std::vector<float> p(3 * np), s(np);
  std::memcpy(p.data(), pts.data(), pts.size());
  std::memcpy(s.data(), val.data(), val.size());
  for (size_t i = 0; i < np; ++i)
    m.vertices[i] = {p[3 * i], p[3 * i + 1], p[3 * i + 2], s[i]};
  for (int a = 0; a < 3; ++a)
  {
    double lo = np ? p[a] : 0, hi = np ? p[a] : -1;
    for (size_t i = 0; i < np; ++i)
      lo = std::min<double>(lo, p[3 * i + a]), hi = std::max<double>(hi, p[3 * i + a]);
    m.bounds[2 * a] = lo, m.bounds[2 * a + 1] = hi;
  }
  m.tetrahedra.resize(ids.size() / 16);
  std::memcpy(m.tetrahedra.data(), ids.data(), ids.size());
  for (const Tetrahedron& t : m.tetrahedra)
    for (int32_t v : t.v)
      if (v < 0 || static_cast<size_t>(v) >= np)
        fail("tets.u32 names a point past points.f32");
  std::ifstream e(dir + "/engine.txt");
  std::string word;
  int version = 0, clampBelow = 1, clampAbove = 1;
  size_t nodes = 0, cameras = 0;
  if (!(e >> word >> version) || word != "cellproj-scene" || version != 1)
    fail("engine.txt is not a cellproj-scene 1 file");
  if (!(e >> word >> nodes >> clampBelow >> clampAbove >> m.colorMap.unitDistance) ||
    word != "colormap" || nodes == 0)
    fail("engine.txt: no colour map");
  m.colorMap.clampBelow = clampBelow != 0;
  m.colorMap.clampAbove = clampAbove != 0;
  for (size_t i = 0; i < nodes; ++i)
  {
    ColorMapNode n;
    if (!(e >> n.s >> n.r >> n.g >> n.b >> n.tau))
      fail("engine.txt: a colour map node is short");
    n.tau = static_cast<float>(n.tau / m.colorMap.unitDistance);
    m.colorMap.nodes.push_back(n);
  }
  if (!(e >> word >> cameras) || word != "cameras" || cameras == 0)
    fail("engine.txt: no cameras");
  m.cameras.resize(cameras);
  for (BenchMesh::Camera& c : m.cameras)
  {
    for (double* v : {c.position, c.focal, c.up})
      e >> v[0] >> v[1] >> v[2];
    if (!(e >> c.angle >> c.clip[0] >> c.clip[1]))
      fail("engine.txt: a camera is short");
  }
  return m;
}

double median(std::vector<double> v)
{
  if (v.empty())
    return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::vector<int> parseList(const std::string& s)
{
  std::vector<int> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    out.push_back(std::atoi(item.c_str()));
  return out;
}

struct Options
{
  std::vector<int> extents = {32, 64};
  std::vector<int> budgetsMiB = {0, 16384};
  std::vector<int> meshBudgetsMiB = {0};
  int res = 1024, frames = 12, cpuFrames = 3, hires = 4096, bytes = 0, nodes = 0, sampled = 0;
  int tile = 0; // 0: RenderOptions' default
  double zoom = 1.0;
  std::string out, image, main = "cuda", scene;
};

struct Row
{
  std::string label;
  int64_t tets = 0;
  int res = 0;
  uint64_t budgetMiB = 0, meshBudgetMiB = 0;
  bool bytes = false;
  double sweeps = 0, sentMiB = 0, vsFirst = -1; // vsFirst: max diff against another budget's image
  double wall = 0, project = 0, extract = 0, effect = 0, sort = 0, composite = 0, transfer = 0;
  double sentBeside = 0; // a streamed mesh's sends, beside the kernels (transfer: waited for)
  double records = 0, composited = 0, resorted = 0, passes = 0, deviceMiB = 0, cpu = 0, diff = -1;
  double bin = 0, tiles = 0; // the CPU backend's stages (--main openmp)
  int frames = 0, cpuFramesRun = 0;
};

// The layout a CPU frame's budget left, to stderr (the frame's log).
void printLayout(const char* backend, const RenderStats& s)
{
  std::cerr << backend << " layout: " << s.tileSize << "-pixel tiles, " << s.hashBlocks
            << " hash block(s), " << s.threads << " thread(s)"
            << (s.budgetExceeded ? ", over the budget" : "") << "\n";
}

double maxDiff(const Image& a, const Image& b)
{
  double d = 0;
  for (size_t i = 0; i < a.rgba.size() && i < b.rgba.size(); ++i)
    d = std::max(d, static_cast<double>(std::fabs(a.rgba[i] - b.rgba[i])));
  return d;
}

// Premultiplied RGBA over black, as binary PPM.
void writePpm(const std::string& path, const Image& img)
{
  std::ofstream f(path, std::ios::binary);
  f << "P6\n" << img.width << " " << img.height << "\n255\n";
  for (int y = img.height - 1; y >= 0; --y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 3; ++c)
      {
        const float v = img.rgba[4 * (static_cast<size_t>(y) * img.width + x) + c];
        f.put(static_cast<char>(std::lround(255.0f * std::min(1.0f, std::max(0.0f, v)))));
      }
}

// GPU frames (after two warm-ups) and, on the first of them, OpenMP frames.
Row run(Backend& gpu, Backend* cpu, const BenchMesh& w, int res, uint64_t budgetMiB, int frames,
  int cpuFrames, const Options& o, const std::string& imagePath = std::string(), bool bytes = false,
  uint64_t meshBudgetMiB = 0, Image* firstImage = nullptr)
{
  Row row;
  row.meshBudgetMiB = meshBudgetMiB;
  row.tets = static_cast<int64_t>(w.tetrahedra.size());
  row.res = res;
  row.budgetMiB = budgetMiB;
  const Mesh mesh = w.view();
  const ColorMap cm = o.nodes > 0 ? scenes::denseColorMap(o.nodes)
    : w.colorMap.nodes.empty()    ? waveletColorMap()
                                  : w.colorMap;
  RenderOptions opt;
  if (o.sampled > 0)
  {
    opt.integration = Integration::Sampled;
    opt.samplesPerCell = o.sampled;
  }
  if (o.tile > 0)
    opt.tileSize = o.tile;
  opt.memoryBudget = budgetMiB << 20;
  opt.meshBudget = meshBudgetMiB << 20;
  opt.bytes = bytes;
  row.bytes = bytes;
  std::vector<double> wall, pr, ex, ef, so, co, tr, sb, rec, comp, rsp, pa, dev, bi, ti, sw, sent;
  Image img, first;
  std::string error;
  for (int f = -2; f < frames; ++f)
  {
    const View v = w.frameView(res, std::max(f, 0), frames, o.zoom);
    RenderStats s;
    const auto t0 = std::chrono::steady_clock::now();
    if (!gpu.render(mesh, cm, v, opt, img, s, error))
    {
      std::cerr << "GPU frame failed: " << error << "\n";
      std::exit(1);
    }
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (f < 0)
      continue;
    if (f == 0)
    {
      first = img;
      if (s.threads > 0) // a CPU backend (--main openmp)
        printLayout("OpenMP", s);
      if (bytes && first.rgba.empty() && !gpu.readFloatImage(first.rgba))
      {
        std::cerr << "the bytes-only frame's float image is not on the device\n";
        std::exit(1);
      }
      if (!imagePath.empty())
        writePpm(imagePath, img);
    }
    wall.push_back(t);
    pr.push_back(s.projectSeconds);
    ex.push_back(s.extractSeconds);
    ef.push_back(s.effectSeconds);
    so.push_back(s.sortSeconds);
    co.push_back(s.compositeSeconds);
    tr.push_back(s.transferSeconds);
    sb.push_back(s.sendSeconds);
    bi.push_back(s.binSeconds);
    ti.push_back(s.tileSeconds);
    rec.push_back(static_cast<double>(s.records));
    comp.push_back(static_cast<double>(s.recordsComposited));
    rsp.push_back(static_cast<double>(s.pixelsResorted));
    pa.push_back(s.passes);
    dev.push_back(s.deviceBytes / 1048576.0);
    sw.push_back(s.meshSweeps);
    sent.push_back(s.meshUploadBytes / 1048576.0);
  }
  if (firstImage)
    *firstImage = first;
  row.frames = frames;
  row.wall = median(wall);
  row.project = median(pr);
  row.extract = median(ex);
  row.effect = median(ef);
  row.sort = median(so);
  row.composite = median(co);
  row.transfer = median(tr);
  row.sentBeside = median(sb);
  row.bin = median(bi);
  row.tiles = median(ti);
  row.records = median(rec);
  row.composited = median(comp);
  row.resorted = median(rsp);
  row.passes = median(pa);
  row.sweeps = median(sw);
  row.sentMiB = median(sent);
  row.deviceMiB = *std::max_element(dev.begin(), dev.end());
  if (cpu && cpuFrames > 0)
  {
    std::vector<double> ct;
    for (int f = 0; f < cpuFrames && f < frames; ++f)
    {
      const View v = w.frameView(res, f, frames, o.zoom);
      RenderStats s;
      Image c;
      const auto t0 = std::chrono::steady_clock::now();
      if (!cpu->render(mesh, cm, v, opt, c, s, error))
      {
        std::cerr << "OpenMP frame failed: " << error << "\n";
        break;
      }
      ct.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      if (f == 0)
      {
        row.diff = maxDiff(first, c);
        printLayout("OpenMP", s);
      }
    }
    row.cpu = median(ct);
    row.cpuFramesRun = static_cast<int>(ct.size());
  }
  return row;
}

std::string markdown(const std::vector<Row>& rows)
{
  std::ostringstream o;
  o << "| tets | image | budget MiB | mesh budget MiB | sweeps | sent MiB | passes | records (M) | "
       "composited (M) | pixels re-sorted | GPU ms (wall) | project | "
       "extract | effect | sort | composite | transfer | sent beside | device MiB | OpenMP ms | "
       "speed-up | max "
       "diff | vs first |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|--"
       "-|"
       "\n";
  char buf[512];
  for (const Row& r : rows)
  {
    std::snprintf(buf, sizeof buf,
      "| %.2fM | %d^2%s | %s | %s | %.0f | %.0f | %.0f | %.6g | %.6g | %.0f | %.2f | %.2f | %.2f | "
      "%.2f | %.2f | %.2f "
      "| %.2f | %.2f | "
      "%.0f | %s | %s | %s | %s |\n",
      r.tets / 1e6, r.res, r.bytes ? " bytes" : "",
      r.budgetMiB ? std::to_string(r.budgetMiB).c_str() : "default",
      r.meshBudgetMiB ? std::to_string(r.meshBudgetMiB).c_str() : "default", r.sweeps, r.sentMiB,
      r.passes, r.records / 1e6, r.composited / 1e6, r.resorted, 1e3 * r.wall, 1e3 * r.project,
      1e3 * r.extract, 1e3 * r.effect, 1e3 * r.sort, 1e3 * r.composite, 1e3 * r.transfer,
      1e3 * r.sentBeside, r.deviceMiB,
      r.cpuFramesRun ? std::to_string(static_cast<int>(1e3 * r.cpu)).c_str() : "-",
      r.cpuFramesRun ? std::to_string(r.cpu / r.wall).substr(0, 6).c_str() : "-",
      r.diff >= 0 ? std::to_string(r.diff).substr(0, 8).c_str() : "-",
      r.vsFirst >= 0 ? std::to_string(r.vsFirst).substr(0, 8).c_str() : "-");
    o << buf;
  }
  return o.str();
}

// The CPU backend's own stages: projection (and near clipping), binning
// into tiles, the tiles.
std::string cpuStages(const std::vector<Row>& rows)
{
  std::ostringstream o;
  o << "| tets | image | wall ms | project | bin | tiles |\n|---|---|---|---|---|---|\n";
  char buf[256];
  for (const Row& r : rows)
  {
    std::snprintf(buf, sizeof buf, "| %.2fM | %d^2 | %.2f | %.2f | %.2f | %.2f |\n", r.tets / 1e6,
      r.res, 1e3 * r.wall, 1e3 * r.project, 1e3 * r.bin, 1e3 * r.tiles);
    o << buf;
  }
  return o.str();
}

} // namespace

int main(int argc, char** argv)
{
  Options o;
  for (int i = 1; i + 1 < argc; i += 2)
  {
    const std::string a = argv[i], b = argv[i + 1];
    if (a == "--extents")
      o.extents = parseList(b);
    else if (a == "--scene")
      o.scene = b;
    else if (a == "--budgets")
      o.budgetsMiB = parseList(b);
    else if (a == "--res")
      o.res = std::atoi(b.c_str());
    else if (a == "--frames")
      o.frames = std::max(1, std::atoi(b.c_str()));
    else if (a == "--cpu-frames")
      o.cpuFrames = std::atoi(b.c_str());
    else if (a == "--hires")
      o.hires = std::atoi(b.c_str());
    else if (a == "--out")
      o.out = b;
    else if (a == "--image")
      o.image = b;
    else if (a == "--main")
      o.main = b;
    else if (a == "--bytes")
      o.bytes = std::atoi(b.c_str());
    else if (a == "--nodes")
      o.nodes = std::atoi(b.c_str());
    else if (a == "--sampled")
      o.sampled = std::atoi(b.c_str());
    else if (a == "--mesh-budgets")
      o.meshBudgetsMiB = parseList(b);
    else if (a == "--tile")
      o.tile = std::atoi(b.c_str());
    else if (a == "--zoom")
      o.zoom = std::max(1e-3, std::atof(b.c_str()));
    else if (a == "--cpu-target" && !useRecordColorTarget(b))
    {
      std::fprintf(
        stderr, "--cpu-target %s: not one of this build's and CPU's targets\n", b.c_str());
      return 2;
    }
  }
  std::string why;
  // --main openmp: the same frames without a GPU, to check the scene here.
  // --main host: the CUDA pipeline on this CPU (HostExec.h), for its
  // counts (records, composited, re-sorted pixels) where there is no GPU.
  auto gpu = o.main == "host"
    ? hostexec::testBackend("host", why)
    : createBackend(o.main == "openmp" ? BackendKind::OpenMP : BackendKind::Cuda, why);
  if (!gpu)
  {
    std::cerr << "no CUDA backend: " << why << "\n";
    return 1;
  }
  auto cpu = createBackend(BackendKind::OpenMP, why);
  std::vector<Row> rows;
  // The meshes in turn: a scene's, or the wavelets (each built when its
  // turn comes: the large ones take much memory).
  const size_t meshes = o.scene.empty() ? o.extents.size() : 1;
  for (size_t mi = 0; mi < meshes; ++mi)
  {
    const auto t0 = std::chrono::steady_clock::now();
    const BenchMesh w = o.scene.empty() ? makeWavelet(o.extents[mi]) : loadScene(o.scene);
    std::cerr << (o.scene.empty() ? "wavelet extent " + std::to_string(w.extent) : o.scene) << ": "
              << w.tetrahedra.size() << " tetrahedra, " << w.vertices.size()
              << " vertices, built in "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
              << " s\n";
    for (size_t b = 0; b < o.budgetsMiB.size(); ++b)
    {
      // The OpenMP reference once per mesh (its time does not depend on the
      // GPU's budget).
      Image firstOfMesh;
      for (size_t m = 0; m < o.meshBudgetsMiB.size(); ++m)
      {
        Image img;
        rows.push_back(run(*gpu, b == 0 && m == 0 ? cpu.get() : nullptr, w, o.res,
          static_cast<uint64_t>(o.budgetsMiB[b]), o.frames, o.cpuFrames, o,
          (b == 0 && m == 0 && mi == 0) ? o.image : std::string(), false,
          static_cast<uint64_t>(o.meshBudgetsMiB[m]), &img));
        if (m == 0)
          firstOfMesh = std::move(img);
        else
          rows.back().vsFirst = maxDiff(firstOfMesh, img);
        std::cerr << markdown({rows.back()});
      }
    }
    if (o.bytes && !o.budgetsMiB.empty())
    {
      rows.push_back(run(*gpu, nullptr, w, o.res, static_cast<uint64_t>(o.budgetsMiB[0]), o.frames,
        0, o, std::string(), true));
      std::cerr << markdown({rows.back()});
    }
    if (o.hires > 0 && mi == 0)
    {
      rows.push_back(run(*gpu, nullptr, w, o.hires, 0, std::max(3, o.frames / 4), 0, o));
      std::cerr << markdown({rows.back()});
    }
  }
  std::string table = markdown(rows);
  if (o.main == "openmp")
    table += "\n" + cpuStages(rows);
  std::cout << table;
  if (!o.out.empty())
  {
    std::ofstream f(o.out);
    f << "Medians over the timed frames (after two warm-ups); stage times are cudaEvent device "
         "times summed over the frame's passes; OpenMP on "
      << (o.cpuFrames > 0 ? std::to_string(o.cpuFrames) : std::string("no"))
      << " of the same frames.\n\n"
      << table;
  }
  return 0;
}
