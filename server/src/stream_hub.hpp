#pragma once
// The stream hub (CONTRACT §3): per job, its WebSocket subscribers. Step messages are offered to
// each subscriber, which drops them when its queue is full (a slow client never slows the
// simulation); lifecycle messages (task, frame, run_finished, job_finished) are never dropped.
//
// Late joiners: a job's lifecycle messages are stored before they are published, both under the
// job's lifecycle lock; a subscriber replays the stored ones under the same lock and then joins
// the live feed, so it sees each message exactly once and in order.
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace veritas::server {

using Message = std::shared_ptr<const std::string>;

class StreamSubscriber {
 public:
  virtual ~StreamSubscriber() = default;
  /// A step message of `run` at `step`: may be dropped.
  virtual void offer_step(const Message& message, int run, long step) = 0;
  /// Never dropped.
  virtual void deliver(const Message& message) = 0;
  /// The job ended: send what is queued, then close normally.
  virtual void finish() = 0;
};

class StreamHub {
 public:
  /// Adds the subscriber to the job's channel after `replay` (called under the job's lifecycle
  /// lock) returned the stored messages, which are delivered first. `replay` also says whether
  /// the job already ended: then the subscriber is finished at once and not kept.
  struct Replay {
    std::vector<Message> messages;
    bool job_ended = false;
  };
  void subscribe(const std::string& job_id, const std::shared_ptr<StreamSubscriber>& subscriber,
                 const std::function<Replay()>& replay);
  void unsubscribe(const std::string& job_id, const StreamSubscriber* subscriber);

  void publish_step(const std::string& job_id, int run, long step, const Message& message);
  /// Stores (with `store`, under the lifecycle lock) and delivers a lifecycle message.
  void publish_lifecycle(const std::string& job_id, const Message& message, const std::function<void()>& store);
  /// Several at once (one store call, one commit).
  void publish_lifecycle(const std::string& job_id, const std::vector<Message>& messages, const std::function<void()>& store);
  /// Stores and delivers job_finished, then finishes every subscriber and forgets the channel.
  void publish_job_finished(const std::string& job_id, const Message& message, const std::function<void()>& store);
  /// As above when `store` (under the lifecycle lock) answers a message: a cancellation that
  /// ended the job at once; nullopt delivers nothing.
  void publish_job_finished_if(const std::string& job_id, const std::function<std::optional<Message>()>& store);

  int subscribers(const std::string& job_id);

 private:
  struct Channel {
    std::mutex lifecycle;  // store + publish of lifecycle messages; replay + join
    std::mutex members_mutex;
    std::vector<std::weak_ptr<StreamSubscriber>> members;
    std::vector<std::shared_ptr<StreamSubscriber>> snapshot();
  };
  std::shared_ptr<Channel> channel(const std::string& job_id);

  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<Channel>> channels_;
};

}  // namespace veritas::server
