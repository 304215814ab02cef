// The learning curve as a PNG, drawn with OpenCV's primitives (no plotting library here).
#include <fmt/format.h>

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tools/rfgrasp-train/trainer.hpp"

namespace rfgrasp::train {

Expected<void> writeCurvePng(const std::vector<CurveRow>& curve, const std::string& path) {
  if (curve.empty()) return fail(ErrorCode::kInvalidArgument, "an empty learning curve");
  const int W = 900, H = 520, left = 70, right = 20, top = 40, bottom = 60;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const int pw = W - left - right, ph = H - top - bottom;
  const double n = std::max<double>(1, static_cast<double>(curve.back().iteration));
  // Loss, smoothed over the success window, scaled to its own maximum (right axis).
  std::vector<double> loss(curve.size());
  double acc = 0.0, loss_max = 1e-9;
  const std::size_t win = 25;
  for (std::size_t i = 0; i < curve.size(); ++i) {
    acc += curve[i].loss;
    if (i >= win) acc -= curve[i - win].loss;
    loss[i] = acc / static_cast<double>(std::min(i + 1, win));
    loss_max = std::max(loss_max, loss[i]);
  }
  const auto px = [&](double it) { return left + static_cast<int>(it / n * pw); };
  const auto py = [&](double v) {
    return top + ph - static_cast<int>(std::clamp(v, 0.0, 1.0) * ph);
  };
  cv::rectangle(img, {left, top}, {left + pw, top + ph}, cv::Scalar(0, 0, 0), 1);
  for (int k = 1; k < 5; ++k) {
    const int y = top + ph * k / 5;
    cv::line(img, {left, y}, {left + pw, y}, cv::Scalar(225, 225, 225), 1);
    cv::putText(img, fmt::format("{:.1f}", 1.0 - 0.2 * k), {left - 40, y + 5},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1);
  }
  for (std::size_t i = 1; i < curve.size(); ++i) {
    const double a = curve[i - 1].iteration, b = curve[i].iteration;
    cv::line(img, {px(a), py(curve[i - 1].success_rate)}, {px(b), py(curve[i].success_rate)},
             cv::Scalar(200, 120, 0), 2, cv::LINE_AA);
    cv::line(img, {px(a), py(curve[i - 1].target_rate)}, {px(b), py(curve[i].target_rate)},
             cv::Scalar(0, 160, 0), 2, cv::LINE_AA);
    cv::line(img, {px(a), py(loss[i - 1] / loss_max)}, {px(b), py(loss[i] / loss_max)},
             cv::Scalar(0, 0, 220), 1, cv::LINE_AA);
  }
  cv::putText(img, "rfgrasp-train learning curve", {left, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6,
              cv::Scalar(0, 0, 0), 1);
  cv::putText(img, fmt::format("iteration (0 .. {})", static_cast<int>(n)),
              {left + pw / 2 - 80, H - 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1);
  cv::putText(img, "grasp success (any)", {left + 10, top + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(200, 120, 0), 1);
  cv::putText(img, "target success", {left + 10, top + 40}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 160, 0), 1);
  cv::putText(img, fmt::format("Huber loss (avg {}), max {:.4f}", win, loss_max),
              {left + 10, top + 60}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 220), 1);
  try {
    if (!cv::imwrite(path, img)) return fail(ErrorCode::kIo, fmt::format("cannot write {}", path));
  } catch (const cv::Exception& e) {
    return fail(ErrorCode::kIo, fmt::format("writing {}: {}", path, e.what()));
  }
  return {};
}

}  // namespace rfgrasp::train
