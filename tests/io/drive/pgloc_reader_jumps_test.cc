// Issue 16, items 5 and 6: absurd times (1e50, 1e308) and a time far outside
// its neighbours are the bad rows, not the good rows after them; a truth row
// kilometres away from its neighbours is a bad row. The batch reader and the
// row stream keep the same rows.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/drive/pgloc_reader.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

class PglocReaderJumpsTest : public testutil::TempDirTest {
 protected:
  // can.csv with rows at 1000 + 0.1 k s (k = 0..n-1); row k is on line k + 2.
  // `replace` maps a row index to its replacement time text.
  void WriteCan(int n, int wild_row = -1, const char* wild_t = "") {
    std::string s = "t,speed,yaw_rate\n";
    char buf[64];
    for (int k = 0; k < n; ++k) {
      if (k == wild_row) {
        s += std::string(wild_t) + ",10.0,0.0\n";
        continue;
      }
      std::snprintf(buf, sizeof(buf), "%.1f,10.0,0.0\n", 1000.0 + 0.1 * k);
      s += buf;
    }
    Write("can.csv", s);
  }
  void WriteGnss(const std::string& extra_rows = "") {
    Write("gnss.csv",
          "t,lat,lon\n1000,35.1,136.9\n1001,35.1,136.9001\n" + extra_rows);
  }
  PglocReadOptions Skip() const {
    PglocReadOptions o;
    o.bad_rows.skip = true;
    return o;
  }
  // The rows the stream yields, for comparison with the batch reader.
  std::vector<double> StreamCanTimes(const PglocReadOptions& o, Status* st) {
    auto s = PglocDriveStream::Open(dir_.string(), o);
    EXPECT_TRUE(s.ok()) << s.status().message();
    std::vector<double> t;
    CanSample c;
    while ((*s)->NextCan(&c, st)) t.push_back(c.t_s);
    return t;
  }
  std::vector<TruthSample> StreamTruth(const PglocReadOptions& o, Status* st) {
    auto s = PglocDriveStream::Open(dir_.string(), o);
    EXPECT_TRUE(s.ok()) << s.status().message();
    std::vector<TruthSample> out;
    TruthSample x;
    while ((*s)->NextTruth(&x, st)) out.push_back(x);
    return out;
  }
};

TEST_F(PglocReaderJumpsTest, TimeOf1e308IsTheBadRowAndThe500RowsAfterItStay) {
  WriteCan(601, 100, "1e308");  // line 102
  WriteGnss();
  auto d = ReadPglocDrive(dir_.string(), Skip());
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->can.size(), 600u);
  EXPECT_DOUBLE_EQ(d->can.back().t_s, 1060.0);
  ASSERT_EQ(d->skipped.count, 1);
  EXPECT_EQ(d->skipped.listed[0],
            Path("can.csv") +
                ":102: column 't': absurd time 1e+308 s: outside [-1e10, "
                "1e10] s (317 years from any epoch)");
  Status st;
  EXPECT_EQ(StreamCanTimes(Skip(), &st).size(), 600u);
  EXPECT_TRUE(st.ok()) << st.message();
  // The default policy stops at the wild row, naming it.
  auto stop = ReadPglocDrive(dir_.string(), PglocReadOptions());
  ASSERT_FALSE(stop.ok());
  EXPECT_EQ(stop.status().message(), d->skipped.listed[0]);
}

TEST_F(PglocReaderJumpsTest, AbsurdTimesAreBadRowsInEveryPglocFile) {
  WriteCan(20);
  WriteGnss("1e50,35.1,136.9002\n1002,35.1,136.9003\n");
  Write("rtk.csv", "t,lat,lon\n1000,35.1,136.9\n-1e300,35.1,136.9\n");
  Write("vo.csv", "t0,t1,dx,dy,dyaw\n1000,1e20,1,0,0\n1001,1002,1,0,0\n");
  auto d = ReadPglocDrive(dir_.string(), Skip());
  ASSERT_TRUE(d.ok()) << d.status().message();
  ASSERT_EQ(d->skipped.count, 3);
  EXPECT_EQ(d->skipped.listed[0],
            Path("gnss.csv") +
                ":4: column 't': absurd time 1e+50 s: outside [-1e10, 1e10] s "
                "(317 years from any epoch)");
  EXPECT_EQ(d->skipped.listed[1],
            Path("rtk.csv") +
                ":3: column 't': absurd time -1e+300 s: outside [-1e10, "
                "1e10] s (317 years from any epoch)");
  EXPECT_EQ(d->skipped.listed[2].substr(0, Path("vo.csv").size() + 19),
            Path("vo.csv") + ":2: column 't1': ab");
  EXPECT_EQ(d->gnss.size(), 3u);
  EXPECT_EQ(d->gnss[2].line, 5);  // provenance of each fix
  EXPECT_EQ(d->truth.size(), 1u);
  EXPECT_EQ(d->truth[0].line, 2);
  EXPECT_EQ(d->gnss_path, Path("gnss.csv"));
  EXPECT_EQ(d->truth_path, Path("rtk.csv"));
}

TEST_F(PglocReaderJumpsTest, AWildFiniteStampIsTheBadRowNotTheRowsAfterIt) {
  // 1e9 s in a log on time since start: in range, but the next row is back.
  WriteCan(601, 100, "1000000000");
  WriteGnss();
  auto d = ReadPglocDrive(dir_.string(), Skip());
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->can.size(), 600u);
  ASSERT_EQ(d->skipped.count, 1);
  EXPECT_EQ(d->skipped.listed[0],
            Path("can.csv") +
                ":102: column 't': time jumps 999998990.1 s forward from "
                "1009.9 (line 101) and the next row (line 103) is back at "
                "1010.1: a wild time stamp");
  Status st;
  const std::vector<double> streamed = StreamCanTimes(Skip(), &st);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(streamed.size(), d->can.size());
  for (size_t i = 0; i < streamed.size(); ++i)
    EXPECT_EQ(streamed[i], d->can[i].t_s) << i;
  auto stop = ReadPglocDrive(dir_.string(), PglocReadOptions());
  ASSERT_FALSE(stop.ok());
  EXPECT_EQ(stop.status().message(), d->skipped.listed[0]);
}

TEST_F(PglocReaderJumpsTest, ARealGapIsKept) {
  // 120 s without CAN (a garage), then on: both sides kept, nothing skipped.
  Write("can.csv",
        "t,speed,yaw_rate\n1000,1,0\n1000.1,1,0\n1120.1,1,0\n1120.2,1,0\n");
  WriteGnss();
  for (bool skip : {false, true}) {
    PglocReadOptions o;
    o.bad_rows.skip = skip;
    auto d = ReadPglocDrive(dir_.string(), o);
    ASSERT_TRUE(d.ok()) << d.status().message();
    EXPECT_EQ(d->can.size(), 4u);
    EXPECT_EQ(d->skipped.count, 0);
    Status st;
    EXPECT_EQ(StreamCanTimes(o, &st).size(), 4u);
  }
  // A gap as the last row: nothing says it is out of place.
  Write("can.csv", "t,speed,yaw_rate\n1000,1,0\n1000.1,1,0\n1500,1,0\n");
  auto d = ReadPglocDrive(dir_.string(), PglocReadOptions());
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->can.size(), 3u);
}

TEST_F(PglocReaderJumpsTest, AWildTruthRowKilometresAwayIsABadRow) {
  WriteCan(20);
  WriteGnss();
  // Line 4 is 3,894 km south (35.1 N -> 0.08 N): the next row is back.
  Write("rtk.csv",
        "t,lat,lon\n1000,35.1,136.9\n1000.1,35.1,136.90001\n"
        "1000.2,0.08,136.9\n1000.3,35.1,136.90003\n1000.4,35.1,136.90004\n");
  auto stop = ReadPglocDrive(dir_.string(), PglocReadOptions());
  ASSERT_FALSE(stop.ok());
  EXPECT_EQ(stop.status().message(),
            Path("rtk.csv") +
                ":4: column 'lat/lon': position jumps 3894.05 km in 0.1 s from "
                "the row at line 3 and the next row (line 5) is back: a wild "
                "truth row");
  auto d = ReadPglocDrive(dir_.string(), Skip());
  ASSERT_TRUE(d.ok()) << d.status().message();
  ASSERT_EQ(d->truth.size(), 4u);
  EXPECT_EQ(d->truth[2].line, 5);
  EXPECT_EQ(d->skipped.count, 1);
  EXPECT_EQ(d->skipped.listed[0], stop.status().message());
  Status st;
  const std::vector<TruthSample> streamed = StreamTruth(Skip(), &st);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(streamed.size(), 4u);
  EXPECT_EQ(streamed[2].line, 5);
}

TEST_F(PglocReaderJumpsTest, TruthThatMovesOnAfterAGapIsKept) {
  WriteCan(20);
  WriteGnss();
  // 100 s without truth, 2 km further on (20 m/s): a real gap, kept. And a
  // 50 m RTK float glitch is the reference's own noise, not a bad row.
  Write("rtk.csv",
        "t,lat,lon\n1000,35.1,136.9\n1100,35.1,136.922\n"
        "1101,35.1,136.92222\n1102,35.1005,136.9224\n1103,35.1,136.92266\n");
  auto d = ReadPglocDrive(dir_.string(), PglocReadOptions());
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->truth.size(), 5u);
  EXPECT_EQ(d->skipped.count, 0);
}

}  // namespace
}  // namespace pgloc
