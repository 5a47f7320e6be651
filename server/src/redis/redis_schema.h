#pragma once
// Where the Redis store keeps what, shared by the API side (redis_store.cpp) and the workers
// (redis_worker.cpp). docs/scale-out.md describes the same layout for operators. Private to
// server.
//
//   bluedart:queue           stream, one entry {job: ID} per accepted job; consumer group
//                            "workers". An entry is acknowledged and deleted when its job ends,
//                            so the stream holds exactly the jobs queued or running.
//   bluedart:job:ID          hash: state stage progress error(JSON) doc(JSON status: options,
//                            timings, result) accepted_ms started_ms finished_ms cancel worker
//                            attempts; expires --result-ttl after the job ends.
//   bluedart:upload:ID       the upload as received, kept while the job is queued or running
//                            (nothing accepted is lost), deleted when the job ends.
//   bluedart:output:ID       the output (output_codec.h); expires with the job hash.
//   bluedart:gone:ID         tombstone of an ended job (410 after the hash expired); expires a
//                            day after the job hash.

#include <chrono>
#include <string>

namespace bluedart::server::detail::redis_schema {

inline const std::string kQueue = "bluedart:queue";
inline const std::string kGroup = "workers";
/// Channel on which the id of every job that ends is published (wakes long polls).
inline const std::string kEndedChannel = "bluedart:ended";
inline std::string job_key(const std::string& id) { return "bluedart:job:" + id; }
inline std::string upload_key(const std::string& id) { return "bluedart:upload:" + id; }
inline std::string output_key(const std::string& id) { return "bluedart:output:" + id; }
inline std::string gone_key(const std::string& id) { return "bluedart:gone:" + id; }
/// How much longer than the job hash the tombstone lives.
inline constexpr std::chrono::milliseconds kTombstoneExtra{std::chrono::hours(24)};

/// DELETE. KEYS: job, upload, gone. ARGV: now_ms, error JSON, ttl_ms, tombstone_ttl_ms, id.
/// Returns "missing", "cancelled" (was queued: ended now), "cancelling" (running: the flag is
/// set for its worker) or the terminal state it already had.
inline const std::string kCancelScript = R"lua(
local state = redis.call('HGET', KEYS[1], 'state')
if not state then return 'missing' end
if state == 'queued' then
  redis.call('HSET', KEYS[1], 'state', 'cancelled', 'finished_ms', ARGV[1], 'error', ARGV[2])
  redis.call('PEXPIRE', KEYS[1], ARGV[3])
  redis.call('DEL', KEYS[2])
  redis.call('SET', KEYS[3], '1', 'PX', ARGV[4])
  redis.call('PUBLISH', 'bluedart:ended', ARGV[5])
  return 'cancelled'
end
if state == 'running' then
  redis.call('HSET', KEYS[1], 'cancel', '1')
  return 'cancelling'
end
return state
)lua";

/// A worker takes a job. KEYS: job. ARGV: now_ms, worker name, attempt number.
/// Returns "run" (state is running now), "cancel" (a DELETE came while its last worker ran
/// it: end it as cancelled), "missing", or the terminal state (the entry is stale).
inline const std::string kStartScript = R"lua(
local state = redis.call('HGET', KEYS[1], 'state')
if not state then return 'missing' end
if state ~= 'queued' and state ~= 'running' then return state end
if redis.call('HGET', KEYS[1], 'cancel') == '1' then return 'cancel' end
redis.call('HSET', KEYS[1], 'state', 'running', 'stage', 'check', 'worker', ARGV[2],
           'attempts', ARGV[3])
redis.call('HSETNX', KEYS[1], 'started_ms', ARGV[1])
return 'run'
)lua";

/// A job ends. KEYS: job, output, upload, gone, queue. ARGV: state, finished_ms, error JSON
/// (or ""), doc JSON, stage, progress, ttl_ms, tombstone_ttl_ms, group, entry id, output bytes
/// (or ""), job id (published on kEndedChannel). Only a queued or running job changes (a second worker that ran a claimed job again
/// finds it ended); the entry is acknowledged and deleted either way. Returns the state before.
inline const std::string kFinishScript = R"lua(
local state = redis.call('HGET', KEYS[1], 'state')
if state == 'queued' or state == 'running' then
  redis.call('HSET', KEYS[1], 'state', ARGV[1], 'finished_ms', ARGV[2], 'error', ARGV[3],
             'doc', ARGV[4], 'stage', ARGV[5], 'progress', ARGV[6])
  redis.call('PEXPIRE', KEYS[1], ARGV[7])
  if ARGV[11] ~= '' then redis.call('SET', KEYS[2], ARGV[11], 'PX', ARGV[7]) end
  redis.call('SET', KEYS[4], '1', 'PX', ARGV[8])
  redis.call('PUBLISH', 'bluedart:ended', ARGV[12])
end
redis.call('DEL', KEYS[3])
redis.call('XACK', KEYS[5], ARGV[9], ARGV[10])
redis.call('XDEL', KEYS[5], ARGV[10])
return state or 'missing'
)lua";

/// Removes consumers of the group with nothing pending that have been silent longer than
/// ARGV[1] ms (stopped workers; Redis 7.0 counts the silence from the last delivery, so an idle
/// live worker may be removed too and comes back with its next delivery). Atomic, so a
/// delivery cannot slip in between the check and the removal. KEYS: queue. ARGV: silence_ms,
/// group. Returns the number removed.
inline const std::string kSweepConsumersScript = R"lua(
local ok, consumers = pcall(redis.call, 'XINFO', 'CONSUMERS', KEYS[1], ARGV[2])
if not ok then return 0 end
local removed = 0
for _, consumer in ipairs(consumers) do
  local name, pending, idle
  for i = 1, #consumer, 2 do
    if consumer[i] == 'name' then name = consumer[i + 1]
    elseif consumer[i] == 'pending' then pending = consumer[i + 1]
    elseif consumer[i] == 'idle' then idle = consumer[i + 1] end
  end
  if name and pending == 0 and idle and idle > tonumber(ARGV[1]) then
    redis.call('XGROUP', 'DELCONSUMER', KEYS[1], ARGV[2], name)
    removed = removed + 1
  end
end
return removed
)lua";

}  // namespace bluedart::server::detail::redis_schema
