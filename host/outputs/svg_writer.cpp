#include "outputs/svg_writer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "outputs/number_format.hpp"
#include "subdiv/error.hpp"

namespace subdiv::host {

namespace {

struct Point2 {
  double x = 0, y = 0;
};

// A fixed cabinet projection for 3-D: z recedes up and to the right at half scale.
Point2 project(const double* p, int dim) {
  if (dim == 1) return {p[0], 0};
  if (dim == 2) return {p[0], p[1]};
  const double c = 0.5 * std::cos(std::numbers::pi / 6), s = 0.5 * std::sin(std::numbers::pi / 6);
  return {p[0] + c * p[2], p[1] + s * p[2]};
}

// The parameter at the centre of the basis function of point i of one curve after `level`
// levels (docs/conventions.md), used to draw 1-D curves as graphs.
double curve_parameter(std::size_t i, int level, bool closed, int support) {
  const double k = support - 2;
  const double scale = std::ldexp(1.0, level);
  const double shift = closed ? 0.0 : k * (scale - 1);
  return (static_cast<double>(i) + shift + (k + 1) / 2) / scale;
}

struct Bounds {
  double min_x = INFINITY, min_y = INFINITY, max_x = -INFINITY, max_y = -INFINITY;
  void add(Point2 p) {
    min_x = std::min(min_x, p.x);
    max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y);
    max_y = std::max(max_y, p.y);
  }
};

// Visits every drawn point of the job (input and last level) as 2-D picture coordinates.
template <typename Visit>
void for_each_curve_point(const CurveBatch& batch, int level, int support, Visit visit) {
  for (std::size_t c = 0; c < batch.curve_count(); ++c) {
    const bool closed = batch.closed[c] != 0;
    for (std::size_t i = 0; i < batch.curve_size(c); ++i) {
      const double* p = &batch.coords[(batch.offsets[c] + i) * static_cast<std::size_t>(batch.dim)];
      Point2 q = project(p, batch.dim);
      if (batch.dim == 1) q = {curve_parameter(i, level, closed, support), p[0]};
      visit(c, i, q);
    }
  }
}

class SvgStream {
 public:
  SvgStream(std::FILE* out) : out_(out) {}
  void text(const char* s) { std::fputs(s, out_); }
  void text(const std::string& s) { std::fputs(s.c_str(), out_); }
  void number(double x) { put_number(out_, x, 8); }
  // A point with y flipped (SVG's y grows downwards).
  void point(Point2 p) {
    number(p.x);
    std::fputc(',', out_);
    number(p.y == 0 ? 0.0 : -p.y);
  }

 private:
  std::FILE* out_;
};

std::string escape(const std::string& text) {
  std::string out;
  for (char ch : text) {
    if (ch == '<')
      out += "&lt;";
    else if (ch == '>')
      out += "&gt;";
    else if (ch == '&')
      out += "&amp;";
    else
      out += ch;
  }
  return out;
}

// Stroke styles in user units: `px` is the size of one output pixel in the viewBox's units, so
// lines keep their pixel widths whatever the data's scale (no reliance on vector-effect).
struct Styles {
  std::string faint, bold, fill, fill_outlined, translucent, edges;
};

Styles make_styles(double px) {
  const auto n = [](double x) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.4g", x);
    return std::string(buffer);
  };
  Styles s;
  s.faint = "fill=\"none\" stroke=\"#8a97a8\" stroke-width=\"" + n(1.2 * px) +
            "\" stroke-dasharray=\"" + n(5 * px) + " " + n(3 * px) + "\"";
  s.bold = "fill=\"none\" stroke=\"#c0392b\" stroke-width=\"" + n(2.5 * px) +
           "\" stroke-linejoin=\"round\" stroke-linecap=\"round\"";
  s.fill = "fill=\"#2e86c1\" stroke=\"none\"";
  s.fill_outlined = "fill=\"#2e86c1\" fill-opacity=\"0.35\" stroke=\"#1b4f72\" stroke-width=\"" +
                    n(0.6 * px) + "\"";
  s.translucent = "fill=\"#2e86c1\" fill-opacity=\"0.25\" stroke=\"none\"";
  s.edges = "fill=\"none\" stroke=\"#1b4f72\" stroke-width=\"" + n(0.6 * px) +
            "\" stroke-linejoin=\"round\"";
  return s;
}

// Writes the document header; returns the styles for its scale.
Styles write_header(SvgStream& svg, const Job& job, const Bounds& bounds) {
  double w = bounds.max_x - bounds.min_x, h = bounds.max_y - bounds.min_y;
  // Points near ±1.8e308 span more than a double holds: no viewBox can frame them.
  if (!std::isfinite(w) || !std::isfinite(h)) {
    char x[2][40], y[2][40];
    format_number(x[0], sizeof x[0], bounds.min_x, 3);
    format_number(x[1], sizeof x[1], bounds.max_x, 3);
    format_number(y[0], sizeof y[0], bounds.min_y, 3);
    format_number(y[1], sizeof y[1], bounds.max_y, 3);
    throw InputError(job.label + ": the points span more than a double holds (x " + x[0] + " to " +
                     x[1] + ", y " + y[0] + " to " + y[1] +
                     "), which no SVG viewBox can frame; scale the input or write another format");
  }
  if (!(w > 0) && !(h > 0)) w = h = 1;
  const double pad = 0.04 * std::max(w, h);
  const double span = std::max(w, h);
  w = std::max(w, 0.05 * span) + 2 * pad;
  h = std::max(h, 0.05 * span) + 2 * pad;
  const double x0 = (bounds.min_x + bounds.max_x) / 2 - w / 2;
  const double y0 = -(bounds.min_y + bounds.max_y) / 2 - h / 2;
  const double width = 800;
  const double height = std::clamp(width * h / w, 200.0, 1600.0);
  svg.text("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\"");
  svg.text(" width=\"" + std::to_string(static_cast<int>(width)) + "\" height=\"" +
           std::to_string(static_cast<int>(height)) + "\" viewBox=\"");
  svg.number(x0);
  svg.text(" ");
  svg.number(y0);
  svg.text(" ");
  svg.number(w);
  svg.text(" ");
  svg.number(h);
  svg.text("\" preserveAspectRatio=\"xMidYMid meet\">\n");
  svg.text(
      "<title>" +
      escape(job.label + ": " + job.scheme_name() + ", " + std::to_string(job.levels) + " levels") +
      "</title>\n");
  svg.text("<rect x=\"");
  svg.number(x0);
  svg.text("\" y=\"");
  svg.number(y0);
  svg.text("\" width=\"");
  svg.number(w);
  svg.text("\" height=\"");
  svg.number(h);
  svg.text("\" fill=\"white\"/>\n");
  return make_styles(std::max(w / width, h / height));  // viewBox units per pixel
}

void write_family(std::FILE* out, const Job& job, const CurveJob& curves,
                  const CurveBatch& refined) {
  const int support = curves.scheme.support();
  Bounds bounds;
  const auto add = [&](std::size_t, std::size_t, Point2 p) { bounds.add(p); };
  for_each_curve_point(curves.batch, 0, support, add);
  for_each_curve_point(refined, job.levels, support, add);
  SvgStream svg(out);
  const Styles styles = write_header(svg, job, bounds);
  // Each curve as a polyline (or polygon, if closed): the input faint, the refined bold.
  const auto draw = [&](const CurveBatch& batch, int level, const std::string& style) {
    std::size_t current = static_cast<std::size_t>(-1);
    const auto close_element = [&] {
      if (current != static_cast<std::size_t>(-1)) svg.text("\" " + style + "/>\n");
    };
    // 1-D graphs are never closed polygons: their x is the parameter, not a coordinate.
    for_each_curve_point(batch, level, support, [&](std::size_t c, std::size_t, Point2 p) {
      if (c != current) {
        close_element();
        current = c;
        const bool polygon = batch.closed[c] != 0 && batch.dim > 1;
        svg.text(polygon ? "<polygon points=\"" : "<polyline points=\"");
      } else {
        svg.text(" ");
      }
      svg.point(p);
    });
    close_element();
  };
  draw(curves.batch, 0, styles.faint);
  draw(refined, job.levels, styles.bold);
  svg.text("</svg>\n");
}

void write_family(std::FILE* out, const Job& job, const PieceJob& pieces,
                  const PieceBatch& refined) {
  const int dim = pieces.batch.dim;
  const std::size_t r = static_cast<std::size_t>(pieces.batch.tuple_size);
  const auto vertex = [&](const PieceBatch& batch, std::size_t t, std::size_t v) {
    return project(&batch.coords[(t * r + v) * static_cast<std::size_t>(dim)], dim);
  };
  Bounds bounds;
  for (const PieceBatch* batch : {&pieces.batch, &refined})
    for (std::size_t t = 0; t < batch->piece_count(); ++t)
      for (std::size_t v = 0; v < r; ++v) bounds.add(vertex(*batch, t, v));
  SvgStream svg(out);
  const Styles styles = write_header(svg, job, bounds);

  // One path per style; long paths are split so that no single line grows without bound.
  const auto path = [&](const PieceBatch& batch, const std::string& style, auto subpaths) {
    constexpr std::size_t kPiecesPerPath = 4096;
    for (std::size_t start = 0; start < batch.piece_count(); start += kPiecesPerPath) {
      svg.text("<path d=\"");
      const std::size_t end = std::min(batch.piece_count(), start + kPiecesPerPath);
      for (std::size_t t = start; t < end; ++t) subpaths(batch, t);
      svg.text("\" " + style + "/>\n");
    }
  };
  const auto polyline = [&](const PieceBatch& batch, std::size_t t,
                            std::initializer_list<std::size_t> order, bool closed) {
    bool first = true;
    for (std::size_t v : order) {
      svg.text(first ? "M" : "L");
      first = false;
      svg.point(vertex(batch, t, v));
    }
    if (closed) svg.text("Z");
  };
  const auto outline = [&](const PieceBatch& batch, std::size_t t, bool closed) {
    for (std::size_t v = 0; v < r; ++v) {
      svg.text(v == 0 ? "M" : "L");
      svg.point(vertex(batch, t, v));
    }
    svg.text(closed ? "Z\n" : "\n");
  };

  // The root faint: its outline, or a tetrahedron's six edges.
  const bool closed = pieces.piece != PieceKind::Polyline && r > 2;
  const auto edges = [&](const PieceBatch& b, std::size_t t) {
    // 0-1-2-0-3-1 and 2-3: each of the six edges once.
    polyline(b, t, {0, 1, 2, 0, 3, 1}, false);
    polyline(b, t, {2, 3}, false);
    svg.text("\n");
  };
  if (pieces.piece == PieceKind::Tetrahedron)
    path(pieces.batch, styles.faint, edges);
  else
    path(pieces.batch, styles.faint,
         [&](const PieceBatch& b, std::size_t t) { outline(b, t, closed); });
  if (pieces.piece == PieceKind::Polyline || r == 2) {
    path(refined, styles.bold, [&](const PieceBatch& b, std::size_t t) { outline(b, t, closed); });
  } else if (pieces.piece == PieceKind::Tetrahedron) {
    // Four translucent faces, and the six edges over them.
    path(refined, styles.translucent, [&](const PieceBatch& b, std::size_t t) {
      for (const PieceElement& face : piece_elements(PieceKind::Tetrahedron, 4))
        polyline(
            b, t,
            {static_cast<std::size_t>(face.vertices[0]), static_cast<std::size_t>(face.vertices[1]),
             static_cast<std::size_t>(face.vertices[2])},
            true);
      svg.text("\n");
    });
    path(refined, styles.edges, edges);
  } else if (r == 3) {
    path(refined, styles.fill, [&](const PieceBatch& b, std::size_t t) { outline(b, t, true); });
  } else {
    path(refined, styles.fill_outlined,
         [&](const PieceBatch& b, std::size_t t) { outline(b, t, true); });
  }
  svg.text("</svg>\n");
}

}  // namespace

void write_svg(std::FILE* out, const Job& job, const JobResult& result) {
  visit_result(job, result, [&](const auto& family, const auto& levels) {
    write_family(out, job, family, levels.back());
  });
}

}  // namespace subdiv::host
