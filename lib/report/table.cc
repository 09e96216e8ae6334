#include "report/table.h"

#include <cstdio>

#include "report/json.h"

namespace pgloc {
namespace {

std::string F(double v, int digits = 2) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

std::vector<std::string> MethodNames(const MetricTable& t) {
  std::vector<std::string> names;
  if (!t.rows.empty())
    for (const auto& m : t.rows.front().methods) names.push_back(m.method);
  return names;
}

}  // namespace

std::vector<Metrics> MetricTable::Averages() const {
  const size_t k = rows.empty() ? 0 : rows.front().methods.size();
  std::vector<Metrics> avg(k + 1);
  if (rows.empty()) return avg;
  for (const auto& r : rows) {
    for (size_t i = 0; i <= k; ++i) {
      const Metrics& m = i == 0 ? r.gnss : r.methods[i - 1].metrics;
      avg[i].max_m += m.max_m;
      avg[i].acc_m += m.acc_m;
      avg[i].prec_m += m.prec_m;
      avg[i].rmse_m += m.rmse_m;
      avg[i].n += m.n;
    }
  }
  const double n = static_cast<double>(rows.size());
  for (auto& m : avg) {
    m.max_m /= n;
    m.acc_m /= n;
    m.prec_m /= n;
    m.rmse_m /= n;
  }
  return avg;
}

std::string TableMarkdown(const MetricTable& t, const std::string& title) {
  const auto names = MethodNames(t);
  std::string s = "### " + title + "\n\n| Drive | GNSS Max | GNSS Acc | GNSS Prec |";
  for (const auto& n : names) s += " " + n + " Max | " + n + " Acc | " + n + " Prec |";
  s += " fixes acc/rej | converged | iter |\n|---|---:|---:|---:|";
  for (size_t i = 0; i < names.size(); ++i) s += "---:|---:|---:|";
  s += "---:|---|---:|\n";
  for (const auto& r : t.rows) {
    s += "| " + r.drive + " | " + F(r.gnss.max_m) + " | " + F(r.gnss.acc_m) +
         " | " + F(r.gnss.prec_m) + " |";
    std::string conv, iters;
    for (const auto& m : r.methods) {
      s += " " + F(m.metrics.max_m) + " | " + F(m.metrics.acc_m) + " | " +
           F(m.metrics.prec_m) + " |";
      conv += (conv.empty() ? "" : "/") + std::string(m.converged ? "yes" : "NO");
      iters += (iters.empty() ? "" : "/") + std::to_string(m.iterations);
    }
    s += " " + std::to_string(r.fixes_accepted) + "/" +
         std::to_string(r.fixes_rejected) + " | " + conv + " | " + iters + " |\n";
  }
  const auto avg = t.Averages();
  if (!t.rows.empty()) {
    s += "| **Average** |";
    for (const auto& m : avg)
      s += " " + F(m.max_m) + " | " + F(m.acc_m) + " | " + F(m.prec_m) + " |";
    s += " | | |\n| **Improvement w.r.t. GNSS (%)** | | | |";
    for (size_t i = 1; i < avg.size(); ++i) {
      s += " " + F(ImprovementPercent(avg[0].max_m, avg[i].max_m)) + " | " +
           F(ImprovementPercent(avg[0].acc_m, avg[i].acc_m)) + " | " +
           F(ImprovementPercent(avg[0].prec_m, avg[i].prec_m)) + " |";
    }
    s += " | | |\n";
  }
  s += "\nMetrics in metres at the PPS epochs (paper section 7.2): Max = largest "
       "horizontal error, Acc = norm of the mean error, Prec = standard "
       "deviation about the mean.\n";
  return s;
}

std::string TableCsv(const MetricTable& t) {
  const auto names = MethodNames(t);
  std::string s = "drive,source,max_m,acc_m,prec_m,rmse_m,n,converged,iterations\n";
  auto line = [&](const std::string& d, const std::string& src, const Metrics& m,
                  const std::string& conv, const std::string& it) {
    s += d + "," + src + "," + F(m.max_m, 4) + "," + F(m.acc_m, 4) + "," +
         F(m.prec_m, 4) + "," + F(m.rmse_m, 4) + "," + std::to_string(m.n) +
         "," + conv + "," + it + "\n";
  };
  for (const auto& r : t.rows) {
    line(r.drive, "gnss", r.gnss, "", "");
    for (const auto& m : r.methods)
      line(r.drive, m.method, m.metrics, m.converged ? "1" : "0",
           std::to_string(m.iterations));
  }
  const auto avg = t.Averages();
  if (!t.rows.empty()) {
    line("average", "gnss", avg[0], "", "");
    for (size_t i = 1; i < avg.size(); ++i) line("average", names[i - 1], avg[i], "", "");
    for (size_t i = 1; i < avg.size(); ++i) {
      s += "improvement_percent," + names[i - 1] + "," +
           F(ImprovementPercent(avg[0].max_m, avg[i].max_m), 2) + "," +
           F(ImprovementPercent(avg[0].acc_m, avg[i].acc_m), 2) + "," +
           F(ImprovementPercent(avg[0].prec_m, avg[i].prec_m), 2) + "," +
           F(ImprovementPercent(avg[0].rmse_m, avg[i].rmse_m), 2) + ",,,\n";
    }
  }
  return s;
}

namespace {
void MetricsJson(JsonWriter* w, const Metrics& m) {
  w->BeginObject()
      .Key("max").Number(m.max_m)
      .Key("acc").Number(m.acc_m)
      .Key("prec").Number(m.prec_m)
      .Key("rmse").Number(m.rmse_m)
      .Key("n").Int(m.n)
      .EndObject();
}
}  // namespace

std::string TableJson(const MetricTable& t) {
  const auto names = MethodNames(t);
  JsonWriter w;
  w.BeginObject().Key("drives").BeginArray();
  for (const auto& r : t.rows) {
    w.BeginObject().Key("drive").String(r.drive).Key("gnss");
    MetricsJson(&w, r.gnss);
    w.Key("fixes").BeginObject().Key("accepted").Int(r.fixes_accepted)
        .Key("rejected").Int(r.fixes_rejected).EndObject();
    w.Key("methods").BeginObject();
    for (const auto& m : r.methods) {
      w.Key(m.method).BeginObject().Key("metrics");
      MetricsJson(&w, m.metrics);
      w.Key("converged").Bool(m.converged).Key("usable").Bool(m.usable)
          .Key("iterations").Int(m.iterations).Key("final_cost").Number(m.final_cost)
          .Key("time_s").Number(m.time_s).EndObject();
    }
    w.EndObject().EndObject();
  }
  w.EndArray();
  const auto avg = t.Averages();
  if (!t.rows.empty()) {
    w.Key("average").BeginObject().Key("gnss");
    MetricsJson(&w, avg[0]);
    for (size_t i = 1; i < avg.size(); ++i) {
      w.Key(names[i - 1]);
      MetricsJson(&w, avg[i]);
    }
    w.EndObject().Key("improvement_percent").BeginObject();
    for (size_t i = 1; i < avg.size(); ++i) {
      w.Key(names[i - 1]).BeginObject()
          .Key("max").Number(ImprovementPercent(avg[0].max_m, avg[i].max_m))
          .Key("acc").Number(ImprovementPercent(avg[0].acc_m, avg[i].acc_m))
          .Key("prec").Number(ImprovementPercent(avg[0].prec_m, avg[i].prec_m))
          .EndObject();
    }
    w.EndObject();
  }
  w.EndObject();
  return w.str();
}

}  // namespace pgloc
