#include "gui/series_chart.hpp"

#include <QPainter>
#include <QPainterPath>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace quicksand::gui {
namespace {

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  // An empty or one-value range widened so that it maps to the axis.
  void settle() {
    if (!(lo <= hi)) lo = 0.0, hi = 1.0;
    if (hi == lo) {
      const double d = lo != 0.0 ? 0.05 * std::abs(lo) : 1.0;
      lo -= d, hi += d;
    }
  }
};

// Ticks at 1, 2 or 5 times a power of ten, about five of them over the range.
std::vector<double> ticks(const Range& r) {
  const double raw = (r.hi - r.lo) / 5.0, power = std::pow(10.0, std::floor(std::log10(raw)));
  const double step = power * (raw / power < 1.5 ? 1.0 : raw / power < 3.5 ? 2.0 : raw / power < 7.5 ? 5.0 : 10.0);
  std::vector<double> out;
  for (double t = std::ceil(r.lo / step) * step; t <= r.hi + 1e-9 * step; t += step) out.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  return out;
}

}  // namespace

SeriesChart::SeriesChart(QWidget* parent) : QWidget(parent) { setMinimumSize(240, 160); }

void SeriesChart::set_curves(std::vector<Curve> curves, QString x_label, QString y_label) {
  curves_ = std::move(curves);
  x_label_ = std::move(x_label);
  y_label_ = std::move(y_label);
  update();
}

void SeriesChart::set_cursor(int curve, int point) {
  if (curve < 0 || curve >= static_cast<int>(curves_.size())) return;
  curves_[curve].cursor = point;
  update();
}

void SeriesChart::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  painter.setRenderHint(QPainter::Antialiasing);
  painter.fillRect(rect(), Qt::white);
  if (curves_.empty()) {  // nothing to chart yet: the labels say why
    painter.setPen(QColor(120, 120, 120));
    painter.drawText(rect(), Qt::AlignCenter | Qt::TextWordWrap, y_label_);
    return;
  }
  const QFontMetrics fm = painter.fontMetrics();
  const QRectF plot(fm.horizontalAdvance("-0.0000e+00") + 8, fm.height() + 6,
                    width() - fm.horizontalAdvance("-0.0000e+00") - 16, height() - 3 * fm.height() - 14);
  if (plot.width() < 20 || plot.height() < 20) return;
  Range xr, yr;
  for (const Curve& c : curves_) {
    for (double v : c.x) xr.add(v);
    for (double v : c.y) yr.add(v);
  }
  xr.settle();
  yr.settle();
  auto at = [&](double x, double y) {
    return QPointF(plot.left() + (x - xr.lo) / (xr.hi - xr.lo) * plot.width(),
                   plot.bottom() - (y - yr.lo) / (yr.hi - yr.lo) * plot.height());
  };

  painter.setPen(QPen(QColor(200, 200, 200), 1));
  for (double t : ticks(xr)) {
    const double px = at(t, yr.lo).x();
    painter.drawLine(QPointF(px, plot.top()), QPointF(px, plot.bottom()));
    painter.setPen(Qt::black);
    const QString label = QString::number(t, 'g', 4);
    painter.drawText(QPointF(px - fm.horizontalAdvance(label) / 2.0, plot.bottom() + fm.height()), label);
    painter.setPen(QPen(QColor(200, 200, 200), 1));
  }
  for (double t : ticks(yr)) {
    const double py = at(xr.lo, t).y();
    painter.drawLine(QPointF(plot.left(), py), QPointF(plot.right(), py));
    painter.setPen(Qt::black);
    const QString label = QString::number(t, 'g', 4);
    painter.drawText(QPointF(plot.left() - fm.horizontalAdvance(label) - 4, py + fm.ascent() / 2.0), label);
    painter.setPen(QPen(QColor(200, 200, 200), 1));
  }
  painter.setPen(Qt::black);
  painter.drawRect(plot);
  painter.drawText(QPointF(plot.center().x() - fm.horizontalAdvance(x_label_) / 2.0, height() - 4), x_label_);
  painter.drawText(QPointF(plot.left(), fm.ascent() + 2), y_label_);

  painter.setClipRect(plot.adjusted(-4, -4, 4, 4));
  double legend_x = plot.right();
  for (const Curve& c : curves_) {
    QPainterPath path;
    for (std::size_t k = 0; k < std::min(c.x.size(), c.y.size()); ++k)
      k == 0 ? path.moveTo(at(c.x[k], c.y[k])) : path.lineTo(at(c.x[k], c.y[k]));
    painter.setPen(QPen(c.colour, 1.5, c.dashed ? Qt::DashLine : Qt::SolidLine));
    painter.drawPath(path);
    if (c.cursor >= 0 && c.cursor < static_cast<int>(std::min(c.x.size(), c.y.size()))) {
      painter.setBrush(c.colour);
      painter.setPen(QPen(Qt::black, 1));
      painter.drawEllipse(at(c.x[c.cursor], c.y[c.cursor]), 4.5, 4.5);
      painter.setBrush(Qt::NoBrush);
    }
    legend_x -= fm.horizontalAdvance(c.name) + 30;
    painter.setPen(QPen(c.colour, 2, c.dashed ? Qt::DashLine : Qt::SolidLine));
    painter.drawLine(QPointF(legend_x, plot.top() + 8), QPointF(legend_x + 18, plot.top() + 8));
    painter.setPen(Qt::black);
    painter.drawText(QPointF(legend_x + 22, plot.top() + 8 + fm.ascent() / 2.0 - 1), c.name);
  }
}

}  // namespace quicksand::gui
