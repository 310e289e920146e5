// A growable buffer of bool flags that can be handed out as bool* (std::vector<bool> packs
// bits and cannot; a vector<char> read through bool* is type punning). Used for the validity
// masks of risk-predictor windows.
#pragma once

#include <algorithm>
#include <cstddef>
#include <memory>

namespace sacrwb {

class BoolBuffer {
 public:
  BoolBuffer() = default;
  explicit BoolBuffer(std::size_t n) { resize(n); }
  // Keeps the first min(size, n) flags; new ones are false.
  void resize(std::size_t n) {
    if (n > capacity_) {
      auto grown = std::make_unique<bool[]>(n);  // value-initialised: false
      std::copy(data_.get(), data_.get() + size_, grown.get());
      data_ = std::move(grown);
      capacity_ = n;
    } else if (n > size_) {
      std::fill(data_.get() + size_, data_.get() + n, false);
    }
    size_ = n;
  }
  std::size_t size() const { return size_; }
  bool* data() { return data_.get(); }
  const bool* data() const { return data_.get(); }
  bool& operator[](std::size_t i) { return data_[i]; }
  bool operator[](std::size_t i) const { return data_[i]; }

 private:
  std::unique_ptr<bool[]> data_;
  std::size_t size_ = 0, capacity_ = 0;
};

}  // namespace sacrwb
