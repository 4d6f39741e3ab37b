// A small line chart drawn with QPainter (the viewer's stress path and the region's series): curves
// of y against x with labelled axes, a legend, and a cursor marking one point of each curve (the
// snapshot shown). With no curve it shows its y label as a note (why there is nothing yet).
#pragma once

#include <QColor>
#include <QString>
#include <QWidget>

#include <vector>

namespace quicksand::gui {

struct Curve {
  QString name;
  std::vector<double> x, y;
  QColor colour;
  bool dashed = false;
  int cursor = -1;  // the point the cursor marks; -1 none
};

class SeriesChart : public QWidget {
  Q_OBJECT

 public:
  explicit SeriesChart(QWidget* parent = nullptr);
  void set_curves(std::vector<Curve> curves, QString x_label, QString y_label);
  void set_cursor(int curve, int point);
  const std::vector<Curve>& curves() const { return curves_; }
  QSize sizeHint() const override { return {360, 240}; }

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  std::vector<Curve> curves_;
  QString x_label_, y_label_;
};

}  // namespace quicksand::gui
