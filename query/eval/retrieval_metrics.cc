#include "query/eval/retrieval_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace textile::query {
namespace {

template <typename Label, typename Query>
JudgedRanking JudgeLabels(const Query& query_class, std::span<const Label> ranked_classes,
                          int num_relevant, int num_candidates) {
  JudgedRanking out;
  out.relevant.reserve(ranked_classes.size());
  int listed_relevant = 0;
  for (const Label& c : ranked_classes) {
    const bool hit = c == query_class;
    out.relevant.push_back(hit);
    listed_relevant += hit;
  }
  out.num_relevant = num_relevant < 0 ? listed_relevant : num_relevant;
  out.num_candidates = num_candidates < 0 ? int(ranked_classes.size()) : num_candidates;
  if (out.num_relevant < listed_relevant || out.num_candidates < int(ranked_classes.size()) ||
      out.num_candidates < out.num_relevant) {
    throw std::invalid_argument("ranking lists more items than its relevant or candidate counts");
  }
  return out;
}

int ListedRelevant(const JudgedRanking& r) {
  return int(std::count(r.relevant.begin(), r.relevant.end(), true));
}

void Check(const JudgedRanking& r) {
  if (int(r.relevant.size()) > r.num_candidates || ListedRelevant(r) > r.num_relevant ||
      r.num_relevant > r.num_candidates) {
    throw std::invalid_argument("inconsistent ranking: " + std::to_string(r.relevant.size()) +
                                " listed, " + std::to_string(ListedRelevant(r)) +
                                " relevant listed, R = " + std::to_string(r.num_relevant) +
                                ", N = " + std::to_string(r.num_candidates));
  }
}

}  // namespace

JudgedRanking Judge(std::string_view query_class, std::span<const std::string> ranked_classes,
                    int num_relevant, int num_candidates) {
  return JudgeLabels(query_class, ranked_classes, num_relevant, num_candidates);
}

JudgedRanking Judge(int query_class, std::span<const int> ranked_classes, int num_relevant,
                    int num_candidates) {
  return JudgeLabels(query_class, ranked_classes, num_relevant, num_candidates);
}

double PrecisionAt1(const JudgedRanking& ranking) {
  return !ranking.relevant.empty() && ranking.relevant[0] ? 1.0 : 0.0;
}

double AveragePrecision(const JudgedRanking& ranking) {
  Check(ranking);
  if (ranking.num_relevant == 0) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0;
  int hits = 0;
  for (size_t k = 0; k < ranking.relevant.size(); ++k) {
    if (!ranking.relevant[k]) continue;
    ++hits;
    sum += double(hits) / double(k + 1);
  }
  return sum / ranking.num_relevant;
}

RetrievalScores Score(std::span<const JudgedRanking> rankings) {
  RetrievalScores s;
  s.queries = int(rankings.size());
  for (const JudgedRanking& r : rankings) {
    if (r.num_relevant == 0) continue;
    ++s.scored_queries;
    s.p_at_1 += PrecisionAt1(r);
    s.map += AveragePrecision(r);
  }
  if (s.scored_queries > 0) {
    s.p_at_1 /= s.scored_queries;
    s.map /= s.scored_queries;
  }
  return s;
}

std::vector<CurvePoint> CutoffCurve(std::span<const JudgedRanking> rankings) {
  size_t max_listed = 0;
  double relevant = 0, candidates = 0;
  for (const JudgedRanking& r : rankings) {
    Check(r);
    max_listed = std::max(max_listed, r.relevant.size());
    relevant += r.num_relevant;
    candidates += r.num_candidates;
  }
  // tp at cutoff k, pooled: running hit counts per query.
  std::vector<double> tp(max_listed, 0), listed(max_listed, 0);
  for (const JudgedRanking& r : rankings) {
    int hits = 0;
    for (size_t k = 0; k < max_listed; ++k) {
      if (k < r.relevant.size()) hits += r.relevant[k];
      tp[k] += hits;
      listed[k] += double(std::min(k + 1, r.relevant.size()));
    }
  }
  std::vector<CurvePoint> curve;
  curve.reserve(max_listed);
  const double irrelevant = candidates - relevant;
  for (size_t k = 0; k < max_listed; ++k) {
    const double fp = listed[k] - tp[k];
    const double tn = irrelevant - fp;
    CurvePoint p;
    p.cutoff = int(k + 1);
    p.precision = listed[k] > 0 ? tp[k] / listed[k] : 0;
    p.recall = relevant > 0 ? tp[k] / relevant : 0;
    p.fallout = irrelevant > 0 ? fp / irrelevant : 0;
    p.accuracy = candidates > 0 ? (tp[k] + tn) / candidates : 0;
    curve.push_back(p);
  }
  return curve;
}

std::vector<int> RankByDistance(std::span<const double> distances, int exclude) {
  std::vector<int> order;
  order.reserve(distances.size());
  for (int i = 0; i < int(distances.size()); ++i)
    if (i != exclude) order.push_back(i);
  // NaN ranks last (a strict weak order needs it placed somewhere).
  const auto key = [&](int i) {
    return std::isnan(distances[i]) ? std::numeric_limits<double>::infinity() : distances[i];
  };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key(a) < key(b); });
  return order;
}

}  // namespace textile::query
