#include "stream_hub.hpp"

#include <algorithm>

namespace veritas::server {

std::shared_ptr<StreamHub::Channel> StreamHub::channel(const std::string& job_id) {
  std::lock_guard lock(mutex_);
  auto& c = channels_[job_id];
  if (!c) c = std::make_shared<Channel>();
  return c;
}

std::vector<std::shared_ptr<StreamSubscriber>> StreamHub::Channel::snapshot() {
  std::lock_guard lock(members_mutex);
  std::vector<std::shared_ptr<StreamSubscriber>> live;
  live.reserve(members.size());
  members.erase(std::remove_if(members.begin(), members.end(),
                               [&](const std::weak_ptr<StreamSubscriber>& w) {
                                 auto s = w.lock();
                                 if (!s) return true;
                                 live.push_back(std::move(s));
                                 return false;
                               }),
                members.end());
  return live;
}

void StreamHub::subscribe(const std::string& job_id, const std::shared_ptr<StreamSubscriber>& subscriber,
                          const std::function<Replay()>& replay) {
  const auto c = channel(job_id);
  std::lock_guard lifecycle(c->lifecycle);
  Replay r = replay();
  for (const Message& m : r.messages) subscriber->deliver(m);
  if (r.job_ended) {
    subscriber->finish();
    std::lock_guard members(c->members_mutex);
    if (c->members.empty()) {
      std::lock_guard lock(mutex_);
      const auto it = channels_.find(job_id);
      if (it != channels_.end() && it->second == c) channels_.erase(it);
    }
    return;
  }
  std::lock_guard lock(c->members_mutex);
  c->members.push_back(subscriber);
}

void StreamHub::unsubscribe(const std::string& job_id, const StreamSubscriber* subscriber) {
  std::shared_ptr<Channel> c;
  {
    std::lock_guard lock(mutex_);
    const auto it = channels_.find(job_id);
    if (it == channels_.end()) return;
    c = it->second;
  }
  std::lock_guard lock(c->members_mutex);
  c->members.erase(std::remove_if(c->members.begin(), c->members.end(),
                                  [&](const std::weak_ptr<StreamSubscriber>& w) {
                                    auto s = w.lock();
                                    return !s || s.get() == subscriber;
                                  }),
                   c->members.end());
}

void StreamHub::publish_step(const std::string& job_id, int run, long step, const Message& message) {
  std::shared_ptr<Channel> c;
  {
    std::lock_guard lock(mutex_);
    const auto it = channels_.find(job_id);
    if (it == channels_.end()) return;  // nobody watches
    c = it->second;
  }
  for (const auto& s : c->snapshot()) s->offer_step(message, run, step);
}

void StreamHub::publish_lifecycle(const std::string& job_id, const Message& message, const std::function<void()>& store) {
  const auto c = channel(job_id);
  std::lock_guard lifecycle(c->lifecycle);
  store();
  for (const auto& s : c->snapshot()) s->deliver(message);
}

void StreamHub::publish_lifecycle(const std::string& job_id, const std::vector<Message>& messages,
                                  const std::function<void()>& store) {
  const auto c = channel(job_id);
  std::lock_guard lifecycle(c->lifecycle);
  store();
  const auto members = c->snapshot();
  for (const Message& m : messages)
    for (const auto& s : members) s->deliver(m);
}

void StreamHub::publish_job_finished(const std::string& job_id, const Message& message, const std::function<void()>& store) {
  publish_job_finished_if(job_id, [&]() -> std::optional<Message> {
    store();
    return message;
  });
}

void StreamHub::publish_job_finished_if(const std::string& job_id, const std::function<std::optional<Message>()>& store) {
  const auto c = channel(job_id);
  bool ended = false;
  {
    std::lock_guard lifecycle(c->lifecycle);
    const std::optional<Message> message = store();
    if (message) {
      ended = true;
      for (const auto& s : c->snapshot()) {
        s->deliver(*message);
        s->finish();
      }
      std::lock_guard lock(c->members_mutex);
      c->members.clear();
    }
  }
  if (!ended) return;
  std::lock_guard lock(mutex_);
  const auto it = channels_.find(job_id);
  if (it != channels_.end() && it->second == c) channels_.erase(it);
}

int StreamHub::subscribers(const std::string& job_id) {
  std::shared_ptr<Channel> c;
  {
    std::lock_guard lock(mutex_);
    const auto it = channels_.find(job_id);
    if (it == channels_.end()) return 0;
    c = it->second;
  }
  return static_cast<int>(c->snapshot().size());
}

}  // namespace veritas::server
