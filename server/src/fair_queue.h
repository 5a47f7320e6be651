#pragma once
// A queue that hands out its items round-robin across owners: one FIFO per owner, served in
// the cyclic order of the owners' names starting after the owner served last. So between two
// items of one owner every other owner with items gets at most one, and an owner whose first
// item arrives behind another's backlog is served next (not after one more of the backlog).
// The embedded store's job queue; the Redis store keeps the same layout in Redis
// (redis_schema.h, kTakeScript). Not thread-safe (the store's lock guards it). Private to
// server.

#include <algorithm>
#include <cstddef>
#include <deque>
#include <map>
#include <string>

namespace bluedart::server::detail {

template <class Item>
class FairQueue {
 public:
  /// Appends `item` to `owner`'s FIFO.
  void push(const std::string& owner, Item item) {
    queues_[owner].push_back(std::move(item));
    ++size_;
  }
  /// The first item of the next owner after the one served last (in name order, wrapping).
  /// Precondition: !empty().
  Item pop() {
    auto it = has_served_ ? queues_.upper_bound(last_served_) : queues_.begin();
    if (it == queues_.end()) it = queues_.begin();
    last_served_ = it->first;
    has_served_ = true;
    Item item = std::move(it->second.front());
    it->second.pop_front();
    --size_;
    if (it->second.empty()) queues_.erase(it);
    return item;
  }
  /// Removes `item` from `owner`'s FIFO; false when it is not there.
  bool erase(const std::string& owner, const Item& item) {
    const auto it = queues_.find(owner);
    if (it == queues_.end()) return false;
    const auto at = std::find(it->second.begin(), it->second.end(), item);
    if (at == it->second.end()) return false;
    it->second.erase(at);
    --size_;
    if (it->second.empty()) queues_.erase(it);
    return true;
  }
  /// Every item, in the order pop() would give them; the queue is left empty.
  std::deque<Item> take_all() {
    std::deque<Item> all;
    while (!empty()) all.push_back(pop());
    return all;
  }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }

 private:
  std::map<std::string, std::deque<Item>> queues_;  // owners with items only
  std::string last_served_;
  bool has_served_ = false;
  std::size_t size_ = 0;
};

}  // namespace bluedart::server::detail
