// `blobcast bench throughput` on a tiny workload: every loop runs natively and on the device,
// from the same source, with the same sums (run_throughput fails when they differ).
#include "bench/throughput_bench.h"
#include "test_support.h"

namespace bc::test {
namespace {

TEST(BenchThroughput, NativeAndDeviceLoopsAgreeAndCountTheirTerms)
{
  ThroughputWorkload w;
  w.block_side = 6;
  w.points = 256;
  w.rays = 256;
  w.evaluations = 8;
  w.repeats = 1;
  std::vector<ThroughputRow> rows = run_throughput(runtime(), w, false);
  ASSERT_EQ(rows.size(), 6u);
  for (const ThroughputRow& r : rows) {
    SCOPED_TRACE(r.loop + " / " + r.where);
    EXPECT_GT(r.seconds, 0);
    EXPECT_NE(r.checksum, 0);
  }
  EXPECT_EQ(rows[0].terms, 256.0 * 216);  // every point sums every node
  EXPECT_EQ(rows[2].terms, rows[3].terms);
  EXPECT_GT(rows[2].terms, 0);
  EXPECT_LE(rows[2].terms, 256.0 * 64 * 8);  // at most a full cache per evaluation
}

TEST(BenchThroughput, RejectsAnEmptyWorkload)
{
  ThroughputWorkload w;
  w.evaluations = 0;
  EXPECT_THROW(run_throughput(runtime(), w, false), Error);
}

}  // namespace
}  // namespace bc::test
