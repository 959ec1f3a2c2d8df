// The vector half of the tracer: skeleton -> graph -> strokes joined
// through junctions by direction -> smoothed, simplified polylines.
#include "mannequin/sketch/trace.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <numeric>
#include <string>

#include "mannequin/core/error.h"
#include "trace_internal.h"

namespace mannequin::sketch {

using trace_detail::PaddedBitmap;

namespace {

using Points = std::vector<Eigen::Vector2d>;

double polylineLength(const Points& points) {
  double length = 0;
  for (std::size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  return length;
}

// A node of the skeleton graph: a cluster of junction pixels or a free end.
struct Node {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // centroid, working px
  int pixels = 0;
  bool free_end = false;
  bool merged = false;  // made of several junctions (mergeCloseJunctions)
  int degree = 0;       // edge ends here
};

// A run of skeleton pixels between two nodes (or a loop with none). Its
// points are pixel centres from node[0]'s pixel to node[1]'s pixel,
// inclusive; node -1 is none (a loop without junctions).
struct Edge {
  Points points;
  int node[2] = {-1, -1};
  double length = 0;
  bool removed = false;
};

struct Graph {
  std::vector<Node> nodes;
  std::vector<Edge> edges;
};

Eigen::Vector2d pixelCentre(const PaddedBitmap& image, int i) {
  return {image.xOf(i) + 0.5, image.yOf(i) + 0.5};
}

// Nodes are 8-connected clusters of pixels with 3 or more skeleton
// neighbours (junctions) and pixels with one (free ends); edges are
// followed from every node pixel through the pixels with exactly two, and
// what is left afterwards are closed loops with no node on them.
Graph buildGraph(const PaddedBitmap& skeleton) {
  const auto offsets = skeleton.neighbourOffsets();
  const std::uint8_t* bits = skeleton.bits.data();
  const int size = int(skeleton.bits.size());
  auto neighbours = [&](int i) {
    int n = 0;
    for (int o : offsets) n += bits[i + o];
    return n;
  };
  std::vector<std::int8_t> degree(size, 0);
  std::vector<int> pixels;
  for (int i = 0; i < size; ++i) {
    if (bits[i]) {
      degree[i] = std::int8_t(neighbours(i));
      pixels.push_back(i);
    }
  }

  Graph g;
  std::vector<int> node_of(size, -1);
  std::vector<int> stack;
  for (int i : pixels) {
    if (node_of[i] >= 0) continue;
    if (degree[i] == 1) {
      node_of[i] = int(g.nodes.size());
      Node end;
      end.position = pixelCentre(skeleton, i);
      end.pixels = 1;
      end.free_end = true;
      g.nodes.push_back(end);
    } else if (degree[i] >= 3) {
      const int id = int(g.nodes.size());
      Node node;
      stack.assign(1, i);
      node_of[i] = id;
      while (!stack.empty()) {
        const int p = stack.back();
        stack.pop_back();
        node.position += pixelCentre(skeleton, p);
        ++node.pixels;
        for (int o : offsets) {
          const int q = p + o;
          if (bits[q] && degree[q] >= 3 && node_of[q] < 0) {
            node_of[q] = id;
            stack.push_back(q);
          }
        }
      }
      node.position /= node.pixels;
      g.nodes.push_back(node);
    }
  }

  std::vector<std::uint8_t> visited(size, 0);
  auto finish = [&](Edge& e) {
    e.length = polylineLength(e.points);
    g.edges.push_back(std::move(e));
  };
  for (int p : pixels) {
    if (node_of[p] < 0) continue;
    for (int o : offsets) {
      const int q = p + o;
      if (!bits[q] || node_of[q] == node_of[p]) continue;
      Edge e;
      e.node[0] = node_of[p];
      e.points = {pixelCentre(skeleton, p), pixelCentre(skeleton, q)};
      if (node_of[q] >= 0) {  // two nodes side by side: a one-step edge, made once
        if (q < p) continue;
        e.node[1] = node_of[q];
        finish(e);
        continue;
      }
      if (visited[q]) continue;  // this run was followed from its other end
      int prev = p, cur = q;
      while (true) {
        visited[cur] = 1;
        int next = -1;
        for (int o2 : offsets) {
          const int r = cur + o2;
          if (bits[r] && r != prev) {
            next = r;
            break;
          }
        }
        if (next < 0 || (node_of[next] < 0 && visited[next])) break;  // defensive: ends freely
        e.points.push_back(pixelCentre(skeleton, next));
        if (node_of[next] >= 0) {
          e.node[1] = node_of[next];
          break;
        }
        prev = cur;
        cur = next;
      }
      finish(e);
    }
  }
  // Loops without a junction or an end: a circle, a closed outline.
  for (int s : pixels) {
    if (degree[s] != 2 || visited[s] || node_of[s] >= 0) continue;
    Edge e;
    e.points.push_back(pixelCentre(skeleton, s));
    visited[s] = 1;
    int prev = -1, cur = s;
    while (true) {
      int next = -1;
      for (int o : offsets) {
        const int r = cur + o;
        if (bits[r] && r != prev) {
          next = r;
          break;
        }
      }
      if (next < 0 || next == s || visited[next]) break;
      visited[next] = 1;
      e.points.push_back(pixelCentre(skeleton, next));
      prev = cur;
      cur = next;
    }
    e.points.push_back(e.points.front());
    finish(e);
  }
  return g;
}

void countDegrees(Graph& g) {
  for (Node& n : g.nodes) n.degree = 0;
  for (const Edge& e : g.edges) {
    if (e.removed) continue;
    for (int n : e.node) {
      if (n >= 0) ++g.nodes[n].degree;
    }
  }
}

int findRoot(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

// Thinning splits a crossing of two lines into two junctions joined by a
// short edge (longer the shallower the crossing): such junctions, and short
// loops left at one, become one node, so the crossing can be read straight
// through. Shortest edges first, and only while every junction of a merged
// node stays within `merge_length` of the others: a run of junctions a few
// pixels apart each (overlapping ellipses at an elbow) must not melt into
// one node across the whole joint.
void mergeCloseJunctions(Graph& g, double merge_length) {
  countDegrees(g);
  std::vector<int> parent(g.nodes.size());
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<std::vector<int>> members(g.nodes.size());
  for (std::size_t n = 0; n < g.nodes.size(); ++n) members[n] = {int(n)};
  std::vector<int> order;
  for (std::size_t e = 0; e < g.edges.size(); ++e) {
    const Edge& edge = g.edges[e];
    if (edge.removed || edge.node[0] < 0 || edge.node[1] < 0 || edge.length > merge_length)
      continue;
    if (g.nodes[edge.node[0]].degree < 3 || g.nodes[edge.node[1]].degree < 3) continue;
    order.push_back(int(e));
  }
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return g.edges[a].length < g.edges[b].length; });
  for (int e : order) {
    const int a = findRoot(parent, g.edges[e].node[0]), b = findRoot(parent, g.edges[e].node[1]);
    if (a == b) {
      g.edges[e].removed = true;  // a short loop at one node
      continue;
    }
    bool compact = true;
    for (int i : members[a]) {
      for (int j : members[b]) {
        compact &= (g.nodes[i].position - g.nodes[j].position).norm() <= merge_length;
      }
    }
    if (!compact) continue;
    g.edges[e].removed = true;
    parent[b] = a;
    g.nodes[a].merged = true;
    members[a].insert(members[a].end(), members[b].begin(), members[b].end());
    members[b].clear();
  }
  std::vector<Eigen::Vector2d> sum(g.nodes.size(), Eigen::Vector2d::Zero());
  std::vector<int> count(g.nodes.size(), 0);
  for (std::size_t n = 0; n < g.nodes.size(); ++n) {
    const int r = findRoot(parent, int(n));
    sum[r] += g.nodes[n].pixels * g.nodes[n].position;
    count[r] += g.nodes[n].pixels;
  }
  for (std::size_t n = 0; n < g.nodes.size(); ++n) {
    if (findRoot(parent, int(n)) == int(n)) {
      g.nodes[n].position = sum[n] / count[n];
      g.nodes[n].pixels = count[n];
    }
  }
  for (Edge& e : g.edges) {
    for (int& n : e.node) {
      if (n >= 0) n = findRoot(parent, n);
    }
    if (!e.removed && e.node[0] >= 0 && e.node[0] == e.node[1] && e.length <= merge_length) {
      e.removed = true;
    }
  }
  countDegrees(g);
}

// Spurs: short branches from a junction to a free end, made by thinning a
// blunt line end or a bump of the outline. Returns how many were dropped.
int removeSpurs(Graph& g, double spur_length) {
  countDegrees(g);
  int removed = 0;
  for (Edge& e : g.edges) {
    if (e.removed || e.node[0] < 0 || e.node[1] < 0 || e.length >= spur_length) continue;
    const Node& a = g.nodes[e.node[0]];
    const Node& b = g.nodes[e.node[1]];
    if ((a.degree == 1 && b.degree >= 3) || (b.degree == 1 && a.degree >= 3)) {
      e.removed = true;
      ++removed;
    }
  }
  countDegrees(g);
  return removed;
}

// The points of edge `e` starting from its side `side`'s node.
Points fromSide(const Edge& e, int side) {
  Points p = e.points;
  if (side == 1) std::reverse(p.begin(), p.end());
  return p;
}

Eigen::Vector2d pointAtLength(const Points& p, double s) {
  for (std::size_t i = 1; i < p.size(); ++i) {
    const double l = (p[i] - p[i - 1]).norm();
    if (s <= l && l > 0) return p[i - 1] + (s / l) * (p[i] - p[i - 1]);
    s -= l;
  }
  return p.back();
}

// The direction an edge leaves its node, measured past the first pen
// width (where thinning bends the skeleton towards the junction) over a
// few pen widths.
Eigen::Vector2d leavingDirection(const Edge& e, int side, double pen_width) {
  const Points p = fromSide(e, side);
  const double a = std::min(pen_width, e.length / 3);
  const double b = std::min(a + std::max(4 * pen_width, 10.0), e.length);
  Eigen::Vector2d d = pointAtLength(p, b) - pointAtLength(p, a);
  if (d.norm() < 1e-9) d = p.back() - p.front();
  return d.norm() < 1e-9 ? Eigen::Vector2d::UnitX() : d.normalized();
}

// partner[2 e + side] is the edge end that edge e continues into at the
// node of its side `side`, or -1 where a stroke ends. A node where two
// edges meet always joins them; at a junction, the pairs that bend least
// are joined first, if they bend less than `max_bend` radians.
std::vector<int> pairEnds(const Graph& g, double max_bend, double pen_width) {
  std::vector<int> partner(2 * g.edges.size(), -1);
  std::vector<std::vector<int>> ends(g.nodes.size());
  for (std::size_t e = 0; e < g.edges.size(); ++e) {
    if (g.edges[e].removed) continue;
    for (int side = 0; side < 2; ++side) {
      if (g.edges[e].node[side] >= 0) ends[g.edges[e].node[side]].push_back(int(2 * e + side));
    }
  }
  struct Candidate {
    double bend;
    int a, b;
  };
  std::vector<Candidate> candidates;
  for (const std::vector<int>& at : ends) {
    if (at.size() == 2) {
      partner[at[0]] = at[1];
      partner[at[1]] = at[0];
      continue;
    }
    if (at.size() < 3) continue;
    std::vector<Eigen::Vector2d> dir;
    for (int end : at) dir.push_back(leavingDirection(g.edges[end / 2], end % 2, pen_width));
    candidates.clear();
    for (std::size_t i = 0; i < at.size(); ++i) {
      for (std::size_t j = i + 1; j < at.size(); ++j) {
        // Going in along i and out along j: the bend is the angle between
        // -dir[i] (arriving) and dir[j] (leaving).
        const double bend = std::acos(std::clamp(-dir[i].dot(dir[j]), -1.0, 1.0));
        if (bend <= max_bend) candidates.push_back({bend, at[i], at[j]});
      }
    }
    std::sort(candidates.begin(), candidates.end(),
              [](const Candidate& x, const Candidate& y) { return x.bend < y.bend; });
    for (const Candidate& c : candidates) {
      if (partner[c.a] >= 0 || partner[c.b] >= 0) continue;
      partner[c.a] = c.b;
      partner[c.b] = c.a;
    }
  }
  return partner;
}

struct Chain {
  Points points;
  bool closed = false;
  bool touches_junction = false;  // an end of it stops at a junction
};

// Follows partners from edge to edge into chains of pixel centres.
std::vector<Chain> buildChains(const Graph& g, const std::vector<int>& partner) {
  std::vector<Chain> chains;
  std::vector<std::uint8_t> used(g.edges.size(), 0);
  const int edges = int(g.edges.size());
  for (int e0 = 0; e0 < edges; ++e0) {
    if (used[e0] || g.edges[e0].removed) continue;
    // Walk back from e0 (entered at side 0) to where the chain begins, or
    // all the way round a cycle.
    int e = e0, enter = 0;
    bool cycle = false;
    for (int steps = 0; steps <= edges; ++steps) {
      const int p = partner[2 * e + enter];
      if (p < 0) break;
      e = p / 2;
      enter = 1 - p % 2;  // we arrived at edge p/2's end p%2 from its other end
      if (e == e0 && enter == 0) {
        cycle = true;
        break;
      }
    }
    Chain chain;
    chain.closed = cycle;
    const int start = e, start_enter = enter;
    int last = e, last_enter = enter;
    for (int steps = 0; steps <= edges; ++steps) {
      used[e] = 1;
      last = e;
      last_enter = enter;
      const Points p = fromSide(g.edges[e], enter);
      for (const Eigen::Vector2d& q : p) {
        if (chain.points.empty() || (chain.points.back() - q).squaredNorm() > 1e-12) {
          chain.points.push_back(q);
        }
      }
      const int leave = 2 * e + (1 - enter);
      const int q = partner[leave];
      if (q < 0) break;
      // Through a merged junction, by its centre: the short edges inside
      // it are gone, and the centre is where the lines cross.
      const Node& through = g.nodes[g.edges[e].node[1 - enter]];
      if (through.merged) chain.points.push_back(through.position);
      e = q / 2;
      enter = q % 2;
      if ((e == start && enter == start_enter) || used[e]) break;
    }
    // A stroke that stops at a junction reaches into it: the junction's
    // centre, not the edge's last pixel (after merging, that can be a
    // few pixels short of where the lines meet).
    if (!chain.closed) {
      auto junction = [&](int edge, int side) -> const Node* {
        const int n = g.edges[edge].node[side];
        return n >= 0 && g.nodes[n].degree >= 3 ? &g.nodes[n] : nullptr;
      };
      if (const Node* n = junction(start, start_enter)) {
        chain.points.insert(chain.points.begin(), n->position);
        chain.touches_junction = true;
      }
      if (const Node* n = junction(last, 1 - last_enter)) {
        chain.points.push_back(n->position);
        chain.touches_junction = true;
      }
    }
    // A single edge that is a loop on its own (no node) is closed too.
    if (g.edges[start].node[0] < 0 && g.edges[start].node[1] < 0) chain.closed = true;
    if (chain.closed && (chain.points.front() - chain.points.back()).squaredNorm() > 1e-12) {
      chain.points.push_back(chain.points.front());
    }
    chains.push_back(std::move(chain));
  }
  return chains;
}

// Two passes of [1 2 1] / 4 along the chain: the pixel staircase becomes a
// sub-pixel line. An open chain keeps its ends; a closed one wraps round.
Points smoothChain(const Chain& chain) {
  Points p = chain.points;
  const bool closed = chain.closed && p.size() > 3;
  if (closed) p.pop_back();
  const int n = int(p.size());
  if (n < 3) return chain.points;
  Points q(n);
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < n; ++i) {
      if (!closed && (i == 0 || i == n - 1)) {
        q[i] = p[i];
        continue;
      }
      const Eigen::Vector2d& a = p[(i + n - 1) % n];
      const Eigen::Vector2d& b = p[(i + 1) % n];
      q[i] = 0.25 * (a + 2 * p[i] + b);
    }
    std::swap(p, q);
  }
  if (closed) p.push_back(p.front());
  return p;
}

double distanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Douglas-Peucker on p[first..last], appending the kept points after
// p[first] (exclusive) up to p[last] (inclusive).
void douglasPeucker(const Points& p, int first, int last, double tolerance, Points& out) {
  std::vector<std::pair<int, int>> stack{{first, last}};
  std::vector<std::uint8_t> keep(p.size(), 0);
  keep[first] = keep[last] = 1;
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    double worst = -1;
    int at = -1;
    for (int i = a + 1; i < b; ++i) {
      const double d = distanceToSegment(p[i], p[a], p[b]);
      if (d > worst) {
        worst = d;
        at = i;
      }
    }
    if (at >= 0 && worst > tolerance) {
      keep[at] = 1;
      stack.push_back({a, at});
      stack.push_back({at, b});
    }
  }
  for (int i = first + 1; i <= last; ++i) {
    if (keep[i]) out.push_back(p[i]);
  }
}

Points simplify(const Points& p, bool closed, double tolerance) {
  if (p.size() < 3 || tolerance <= 0) return p;
  Points out{p.front()};
  if (!closed) {
    douglasPeucker(p, 0, int(p.size()) - 1, tolerance, out);
    return out;
  }
  // A closed chain starts and ends at p[0]: split it at the point farthest
  // from there, so each half has a proper chord.
  int far = 1;
  for (int i = 1; i < int(p.size()) - 1; ++i) {
    if ((p[i] - p[0]).squaredNorm() > (p[far] - p[0]).squaredNorm()) far = i;
  }
  douglasPeucker(p, 0, far, tolerance, out);
  douglasPeucker(p, far, int(p.size()) - 1, tolerance, out);
  return out;
}

std::string str(std::string_view s) {
  return std::string(s);
}

[[noreturn]] void throwBlank(std::string_view source) {
  throw InputError(str(source) +
                   ": no ink found: the image looks blank (expected dark pen lines on light "
                   "paper)");
}

// Binarise, clean, check; the shared front of traceInk and traceStages.
PaddedBitmap cleanInk(const WorkingImage& image, const TraceOptions& options,
                      std::string_view source, TraceInfo& info) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError(str(source) + ": trace options: " + why);
  const RasterImage& ink = image.ink;
  if (ink.width <= 0 || ink.height <= 0 ||
      ink.pixels.size() != std::size_t(ink.width) * ink.height || image.source_width <= 0 ||
      image.source_height <= 0) {
    throw InputError(str(source) + ": the image is empty");
  }
  info.width = image.source_width;
  info.height = image.source_height;
  info.working_width = ink.width;
  info.working_height = ink.height;
  info.scale = 0.5 * (image.scaleX() + image.scaleY());

  PaddedBitmap bitmap;
  info.threshold = trace_detail::binarize(ink, options, source, bitmap);
  trace_detail::removeSpecks(bitmap, options.min_speck_size);
  trace_detail::fillPinholes(bitmap, options.min_speck_size);
  const long ink_pixels = bitmap.count();
  info.ink_fraction = double(ink_pixels) / (double(ink.width) * ink.height);
  if (ink_pixels == 0) throwBlank(source);
  // A pen drawing covers a few per cent of the page; this much "ink" is a
  // dark or inverted photo, or paper the threshold could not tell apart.
  if (info.ink_fraction > 0.4) {
    throw InputError(str(source) + ": " + std::to_string(std::lround(100 * info.ink_fraction)) +
                     "% of the image is ink: expected dark pen lines on light paper (a dark or "
                     "inverted photo, or a filled drawing?)");
  }
  return bitmap;
}

}  // namespace

Sketch traceInk(const WorkingImage& image, const TraceOptions& options, std::string_view source,
                TraceInfo* info_out) {
  TraceInfo info;
  PaddedBitmap skeleton = cleanInk(image, options, source, info);
  const long ink_pixels = skeleton.count();
  trace_detail::thinToSkeleton(skeleton);
  info.skeleton_pixels = int(skeleton.count());

  Graph g = buildGraph(skeleton);
  double skeleton_length = 0;
  for (const Edge& e : g.edges) skeleton_length += e.length;
  // Ink area = length x width for lines: the mean pen width.
  info.pen_width = std::max(1.0, skeleton_length > 0 ? ink_pixels / skeleton_length : 1.0);
  const double w = info.pen_width;

  // Spurs first: a short branch ending in a small fork is a branch, not
  // two junctions to merge.
  info.spurs_removed = removeSpurs(g, std::max(3.0, options.spur_length * w));
  mergeCloseJunctions(g, std::max(4.0, 2.5 * w));
  for (const Node& n : g.nodes) info.junctions += n.degree >= 3;
  const std::vector<int> partner =
      pairEnds(g, options.join_angle_deg * std::numbers::pi / 180.0, w);

  Sketch sketch;
  sketch.width = image.source_width;
  sketch.height = image.source_height;
  const double sx = image.scaleX(), sy = image.scaleY();
  for (const Chain& chain : buildChains(g, partner)) {
    // Short pieces on their own are what is left of specks; short pieces
    // between junctions are ink of a dense scribble and stay.
    if (!chain.touches_junction && polylineLength(chain.points) < options.min_stroke_length) {
      continue;
    }
    Points p = simplify(smoothChain(chain), chain.closed, options.simplify_tolerance);
    Stroke stroke;
    stroke.points.reserve(p.size());
    for (const Eigen::Vector2d& q : p) stroke.points.emplace_back(q.x() * sx, q.y() * sy);
    stroke.width = w * info.scale;
    sketch.strokes.push_back(std::move(stroke));
  }
  if (sketch.strokes.empty()) throwBlank(source);
  if (info_out) *info_out = info;
  return sketch;
}

Sketch traceInk(const RasterImage& ink, const TraceOptions& options, std::string_view source,
                TraceInfo* info) {
  WorkingImage image;
  try {
    image = workingImage(ink, options);
  } catch (const InputError& e) {
    throw InputError(str(source) + ": " + e.what());
  }
  return traceInk(image, options, source, info);
}

Sketch tracePng(std::span<const std::byte> png, const TraceOptions& options,
                std::string_view source, TraceInfo* info) {
  return traceInk(decodePngInk(png, options, source), options, source, info);
}

Sketch traceImage(std::span<const std::byte> image, const TraceOptions& options,
                  std::string_view source, TraceInfo* info) {
  if (looksLikeJpeg(image)) {
    return traceInk(decodeJpegInk(image, options, source), options, source, info);
  }
  if (looksLikePng(image)) return tracePng(image, options, source, info);
  throw InputError(str(source) + ": not a PNG or JPEG file");
}

Sketch traceImageFile(const std::filesystem::path& path, const TraceOptions& options,
                      TraceInfo* info) {
  constexpr std::size_t kMaxImageBytes = 256u << 20;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the file");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(path.string() + ": cannot read the file");
  if (std::size_t(size) > kMaxImageBytes) {
    throw InputError(path.string() + ": the file is larger than " + std::to_string(kMaxImageBytes) +
                     " bytes");
  }
  in.seekg(0);
  std::vector<std::byte> bytes(static_cast<std::size_t>(size));
  in.read(reinterpret_cast<char*>(bytes.data()), size);
  if (!in) throw InputError(path.string() + ": cannot read the file");
  return traceImage(bytes, options, path.string(), info);
}

TraceStages traceStages(const WorkingImage& image, const TraceOptions& options,
                        std::string_view source) {
  TraceInfo info;
  PaddedBitmap bitmap = cleanInk(image, options, source, info);
  PaddedBitmap skeleton = bitmap;
  trace_detail::thinToSkeleton(skeleton);
  TraceStages stages;
  stages.width = bitmap.width;
  stages.height = bitmap.height;
  stages.ink.resize(std::size_t(bitmap.width) * bitmap.height);
  stages.skeleton.resize(stages.ink.size());
  for (int y = 0; y < bitmap.height; ++y) {
    for (int x = 0; x < bitmap.width; ++x) {
      stages.ink[std::size_t(y) * bitmap.width + x] = bitmap.bits[bitmap.index(x, y)];
      stages.skeleton[std::size_t(y) * bitmap.width + x] = skeleton.bits[skeleton.index(x, y)];
    }
  }
  return stages;
}

}  // namespace mannequin::sketch
