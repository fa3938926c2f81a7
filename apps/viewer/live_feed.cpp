#include "live_feed.h"

namespace boldray::viewer {

LiveFeed::LiveFeed(std::shared_ptr<engine::LiveRun> live, std::function<void()> wake)
    : live_(std::move(live)), wake_(std::move(wake)) {
  // Volumes the loader took in were applied at once; what follows waits for the UI thread.
  volumes_ = live_->volumes();
  live_->setApply([this](std::function<void()> change) {
    {
      std::lock_guard lock(mutex_);
      changes_.push_back(std::move(change));
    }
    if (wake_) wake_();
  });
  thread_ = std::thread([this] { run(); });
}

LiveFeed::~LiveFeed() {
  live_->cancel();
  thread_.join();
  live_->setApply({});
}

void LiveFeed::run() {
  try {
    while (live_->next()) {
      const Warnings warnings = live_->takeWarnings();
      std::lock_guard lock(mutex_);
      messages_.insert(messages_.end(), warnings.begin(), warnings.end());
      // The record joins the UI's list with the study's change before it (queued in order).
      if (!live_->volumes().empty())
        changes_.push_back([this, record = live_->volumes().back()] {
          if (volumes_.empty() || volumes_.back().path != record.path) volumes_.push_back(record);
        });
    }
  } catch (const std::exception& e) {
    std::lock_guard lock(mutex_);
    messages_.push_back(std::string("the live run stopped: ") + e.what());
  }
  ended_ = true;
  if (wake_) wake_();
}

bool LiveFeed::apply() {
  std::deque<std::function<void()>> changes;
  {
    std::lock_guard lock(mutex_);
    changes.swap(changes_);
  }
  for (const auto& change : changes) change();
  return !changes.empty();
}

std::vector<std::string> LiveFeed::takeMessages() {
  std::lock_guard lock(mutex_);
  std::vector<std::string> out;
  out.swap(messages_);
  return out;
}

}  // namespace boldray::viewer
