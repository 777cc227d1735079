// The allocation counter can fail: allocations through every path it claims to see, made inside
// an armed scope, are each counted; none are counted outside it or on another thread.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

#include "tests/support/allocation_counter.hpp"

namespace beatsim::test {
namespace {

// Keeps the compiler from removing an allocation whose result is unused.
void escape(void* p) { asm volatile("" : : "g"(p) : "memory"); }

TEST(AllocationCounter, SeesMallocFamily) {
  if (!allocation_counting_full()) GTEST_SKIP() << allocation_counting_limit();
  AllocationCounts c;
  {
    const AllocationScope s;
    void* a = std::malloc(24);
    escape(a);
    void* b = std::calloc(3, 8);
    escape(b);
    a = std::realloc(a, 4096);
    escape(a);
    void* d = nullptr;
    ASSERT_EQ(posix_memalign(&d, 64, 100), 0);
    escape(d);
    void* e = std::aligned_alloc(32, 64);
    escape(e);
    for (void* p : {a, b, d, e}) std::free(p);
    c = s.counts();
  }
  EXPECT_EQ(c.malloc, 1u) << describe(c);
  EXPECT_EQ(c.calloc, 1u) << describe(c);
  EXPECT_EQ(c.realloc, 1u) << describe(c);
  EXPECT_EQ(c.aligned, 2u) << describe(c);
  EXPECT_EQ(c.free, 4u) << describe(c);
}

TEST(AllocationCounter, SeesEigenAndOpenCvAllocators) {
  if (!allocation_counting_full()) GTEST_SKIP() << allocation_counting_limit();
  AllocationCounts eigen, opencv;
  {
    const AllocationScope s;
    Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(1000, 0, 1);  // Eigen::internal::aligned_malloc
    escape(v.data());
    eigen = s.counts();
  }
  {
    const AllocationScope s;
    cv::Mat m(64, 64, CV_32F, cv::Scalar(1));  // cv::fastMalloc
    escape(m.data);
    opencv = s.counts();
  }
  std::printf("Eigen::VectorXd(1000): %s\ncv::Mat(64, 64, CV_32F): %s\n", describe(eigen).c_str(),
              describe(opencv).c_str());
  EXPECT_GE(eigen.allocations(), 1u) << "Eigen::VectorXd: " << describe(eigen);
  EXPECT_GE(opencv.allocations(), 1u) << "cv::Mat: " << describe(opencv);
}

// operator new in its forms is counted everywhere, the sanitizer builds included.
TEST(AllocationCounter, SeesEveryOperatorNew) {
  AllocationCounts c;
  {
    const AllocationScope s;
    auto a = std::make_unique<int>(1);
    auto b = std::make_unique<double[]>(16);
    escape(a.get());
    escape(b.get());
    struct alignas(64) Wide {
      double x[8];
    };
    auto w = std::make_unique<Wide>();
    escape(w.get());
    int* n = new (std::nothrow) int(3);
    escape(n);
    delete n;
    c = s.counts();
  }
  EXPECT_EQ(c.operator_new, 4u) << describe(c);
  EXPECT_EQ(c.malloc + c.aligned, 0u) << "operator new counted twice: " << describe(c);
}

TEST(AllocationCounter, CountsOnlyTheArmedThreadInsideTheScope) {
  AllocationCounts c;
  {
    const AllocationScope s;
    std::thread other([] {
      std::vector<double> elsewhere(1000);
      escape(elsewhere.data());
    });
    other.join();
    c = s.counts();
  }
  // std::thread allocates its state with operator new on this thread (one), the vector on the
  // other thread is not counted.
  EXPECT_EQ(c.operator_new, 1u) << describe(c);
}

}  // namespace
}  // namespace beatsim::test
