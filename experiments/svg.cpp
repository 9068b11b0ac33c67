#include "experiments/svg.h"

#include <algorithm>
#include <sstream>

namespace torsomorph {

namespace {
// Model y up -> SVG y down: flip sign of y; the view box takes care of the offset.
std::string pt(const Eigen::Vector2d& p) {
  std::ostringstream s;
  s.precision(6);
  s << p.x() << ',' << -p.y();
  return s.str();
}
std::string escape(const std::string& in) {
  std::string out;
  for (char c : in) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}
}  // namespace

void SvgCanvas::extend(const Eigen::Vector2d& p) {
  lo_ = lo_.cwiseMin(p);
  hi_ = hi_.cwiseMax(p);
}

void SvgCanvas::polyline(const std::vector<Eigen::Vector2d>& points, const std::string& stroke, double width,
                         double opacity) {
  if (points.empty()) return;
  std::ostringstream s;
  s << "<polyline fill=\"none\" stroke=\"" << stroke << "\" stroke-width=\"" << width << "\" stroke-opacity=\""
    << opacity << "\" stroke-linejoin=\"round\" points=\"";
  for (const auto& p : points) {
    s << pt(p) << ' ';
    extend(p);
  }
  s << "\"/>";
  items_.push_back(s.str());
}

void SvgCanvas::polygon(const std::vector<Eigen::Vector2d>& points, const std::string& fill, double opacity,
                        const std::string& stroke, double width) {
  if (points.empty()) return;
  std::ostringstream s;
  s << "<polygon fill=\"" << fill << "\" fill-opacity=\"" << opacity << "\" stroke=\"" << stroke
    << "\" stroke-width=\"" << width << "\" points=\"";
  for (const auto& p : points) {
    s << pt(p) << ' ';
    extend(p);
  }
  s << "\"/>";
  items_.push_back(s.str());
}

void SvgCanvas::circle(const Eigen::Vector2d& c, double r, const std::string& fill, const std::string& stroke,
                       double width) {
  std::ostringstream s;
  s << "<circle cx=\"" << c.x() << "\" cy=\"" << -c.y() << "\" r=\"" << r << "\" fill=\"" << fill << "\" stroke=\""
    << stroke << "\" stroke-width=\"" << width << "\"/>";
  items_.push_back(s.str());
  extend(c - Eigen::Vector2d::Constant(r));
  extend(c + Eigen::Vector2d::Constant(r));
}

void SvgCanvas::cross(const Eigen::Vector2d& c, double size, const std::string& stroke, double width) {
  const double h = 0.5 * size;
  polyline({c + Eigen::Vector2d(-h, -h), c + Eigen::Vector2d(h, h)}, stroke, width);
  polyline({c + Eigen::Vector2d(-h, h), c + Eigen::Vector2d(h, -h)}, stroke, width);
}

void SvgCanvas::text(const Eigen::Vector2d& at, const std::string& str, double size, const std::string& fill) {
  std::ostringstream s;
  s << "<text x=\"" << at.x() << "\" y=\"" << -at.y() << "\" font-family=\"sans-serif\" font-size=\"" << size
    << "\" fill=\"" << fill << "\">" << escape(str) << "</text>";
  items_.push_back(s.str());
  extend(at);
}

void SvgCanvas::image(const std::string& href, const Eigen::Vector2d& top_left, const Eigen::Vector2d& size) {
  std::ostringstream s;
  s << "<image href=\"" << escape(href) << "\" x=\"" << top_left.x() << "\" y=\"" << -top_left.y() << "\" width=\""
    << size.x() << "\" height=\"" << size.y() << "\" preserveAspectRatio=\"none\"/>";
  items_.insert(items_.begin(), s.str());
  extend(top_left);
  extend(top_left + Eigen::Vector2d(size.x(), -size.y()));
}

std::string SvgCanvas::str(double margin, double ppm) const {
  Eigen::Vector2d lo = lo_, hi = hi_;
  if (lo.x() > hi.x()) lo = hi = Eigen::Vector2d::Zero();
  lo -= Eigen::Vector2d::Constant(margin);
  hi += Eigen::Vector2d::Constant(margin);
  const double w = hi.x() - lo.x(), h = hi.y() - lo.y();
  std::ostringstream s;
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w * ppm << "\" height=\"" << h * ppm
    << "\" viewBox=\"" << lo.x() << ' ' << -hi.y() << ' ' << w << ' ' << h << "\">\n"
    << "<rect x=\"" << lo.x() << "\" y=\"" << -hi.y() << "\" width=\"" << w << "\" height=\"" << h
    << "\" fill=\"white\"/>\n";
  for (const auto& item : items_) s << item << '\n';
  if (!title_.empty()) {
    s << "<text x=\"" << lo.x() + 0.25 * margin << "\" y=\"" << -hi.y() + 0.5 * margin
      << "\" font-family=\"sans-serif\" font-size=\"" << std::max(4.0, 0.3 * margin) << "\" fill=\"#222\">"
      << escape(title_) << "</text>\n";
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace torsomorph
