#include "indexer/core/surface.h"

#include <algorithm>
#include <cmath>

namespace textile {

void NormalsToGradients(const cv::Mat& normal, const cv::Mat& mask, cv::Mat* p, cv::Mat* q,
                        cv::Mat* g) {
  CV_Assert(normal.type() == CV_32FC3 && mask.type() == CV_8UC1 && mask.size() == normal.size());
  p->create(normal.size(), CV_32FC1);
  q->create(normal.size(), CV_32FC1);
  g->create(normal.size(), CV_32FC1);
  for (int y = 0; y < normal.rows; ++y) {
    const cv::Vec3f* n = normal.ptr<cv::Vec3f>(y);
    const uchar* m = mask.ptr<uchar>(y);
    float* py = p->ptr<float>(y);
    float* qy = q->ptr<float>(y);
    float* gy = g->ptr<float>(y);
    for (int x = 0; x < normal.cols; ++x) {
      float px = 0, qx = 0;
      if (m[x] && n[x][2] > 0) {
        px = std::clamp(-n[x][0] / n[x][2], -kMaxSlope, kMaxSlope);
        qx = std::clamp(-n[x][1] / n[x][2], -kMaxSlope, kMaxSlope);
      }
      py[x] = px;
      qy[x] = qx;
      gy[x] = std::sqrt(px * px + qx * qx);
    }
  }
}

}  // namespace textile
