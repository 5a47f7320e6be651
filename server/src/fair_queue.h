#pragma once
// A queue that hands out its items round-robin across owners: one FIFO per owner and a ring
// of the owners that have items, so one owner's backlog waits behind at most one item of
// every other owner. The embedded store's job queue; the Redis store keeps the same layout in
// Redis (redis_schema.h). Not thread-safe (the store's lock guards it). Private to server.

#include <algorithm>
#include <cstddef>
#include <deque>
#include <map>
#include <string>

namespace bluedart::server::detail {

template <class Item>
class FairQueue {
 public:
  /// Appends `item` to `owner`'s FIFO; an owner with nothing queued joins the ring at its end.
  void push(const std::string& owner, Item item) {
    std::deque<Item>& fifo = queues_[owner];
    if (fifo.empty()) ring_.push_back(owner);
    fifo.push_back(std::move(item));
    ++size_;
  }
  /// The first item of the owner at the ring's head; that owner moves to the ring's end if it
  /// has more. Precondition: !empty().
  Item pop() {
    const std::string owner = ring_.front();
    ring_.pop_front();
    std::deque<Item>& fifo = queues_[owner];
    Item item = std::move(fifo.front());
    fifo.pop_front();
    --size_;
    if (fifo.empty()) {
      queues_.erase(owner);
    } else {
      ring_.push_back(owner);
    }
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
    if (it->second.empty()) {
      queues_.erase(it);
      ring_.erase(std::find(ring_.begin(), ring_.end(), owner));
    }
    return true;
  }
  /// Every item, ring order of owners then FIFO order; the queue is left empty.
  std::deque<Item> take_all() {
    std::deque<Item> all;
    while (!empty()) all.push_back(pop());
    return all;
  }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }

 private:
  std::map<std::string, std::deque<Item>> queues_;
  std::deque<std::string> ring_;  // owners with items, next to serve first
  std::size_t size_ = 0;
};

}  // namespace bluedart::server::detail
