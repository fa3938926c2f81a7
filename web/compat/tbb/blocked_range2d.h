#pragma once
// Web build: tbb::blocked_range2d (see web_pool.h).

#include "tbb/blocked_range.h"

namespace tbb {

template <typename Value>
class blocked_range2d {
 public:
  blocked_range2d(Value rowBegin, Value rowEnd, Value colBegin, Value colEnd)
      : rows_(rowBegin, rowEnd), cols_(colBegin, colEnd) {}
  const blocked_range<Value>& rows() const { return rows_; }
  const blocked_range<Value>& cols() const { return cols_; }

 private:
  blocked_range<Value> rows_, cols_;
};

}  // namespace tbb
