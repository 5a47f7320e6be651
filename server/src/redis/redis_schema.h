#pragma once
// Where the Redis store keeps what, shared by the API side (redis_store.cpp) and the workers
// (redis_worker.cpp). docs/scale-out.md describes the same layout for operators. Private to
// server.
//
//   bluedart:queue           stream, one entry {job: ID} per job handed to a worker (taken by
//                            kTakeScript, running, or claimable after --claim-after); consumer
//                            group "workers". An entry is acknowledged and deleted when its job
//                            ends.
//   bluedart:tenant_queue:O  list: ids of owner O's queued jobs, oldest first.
//   bluedart:tenants         sorted set (all scores 0, by name): the owners with queued jobs
//                            (an owner is in it while its tenant_queue is not empty).
//   bluedart:last_served     string: the owner whose job was taken last; the next is the
//                            first owner after it in name order, wrapping (fair_queue.h).
//   bluedart:queued          counter: jobs queued, not yet taken (the queue depth).
//   bluedart:active:O        counter: owner O's jobs queued or running (--tenant-max-active).
//   bluedart:jobs:O          sorted set: owner O's job ids scored by submission sequence (the
//                            listing, newest = highest); ids whose hash expired are removed
//                            when a listing meets them, and beyond kListingCap per owner.
//   bluedart:sequence        counter: the submission sequence.
//   bluedart:idempotency:O:K string "FINGERPRINT ID": owner O's Idempotency-Key K; no expiry
//                            while the job is queued or running, then expires with its hash.
//   bluedart:wake            list: one token per submit, popped (BLPOP) by an idle worker;
//                            trimmed to kWakeTokens.
//   bluedart:job:ID          hash: state stage progress error(JSON) doc(JSON status: options,
//                            timings, result) accepted_ms started_ms finished_ms cancel worker
//                            attempts owner idempotency(key name or "") taken("1" once handed
//                            to a worker); expires --result-ttl after the job ends.
//   bluedart:upload:ID       the upload as received, kept while the job is queued or running
//                            (nothing accepted is lost), deleted when the job ends.
//   bluedart:output:ID       the output (output_codec.h); expires with the job hash.
//   bluedart:gone:ID         tombstone of an ended job, holding its owner (410 for that owner,
//                            404 for others, after the hash expired); expires a day after the
//                            job hash.
//   bluedart:changed         pub/sub channel: the id of every job whose state or stage changed
//                            (wakes long polls).

#include <chrono>
#include <string>

namespace bluedart::server::detail::redis_schema {

inline const std::string kQueue = "bluedart:queue";
inline const std::string kGroup = "workers";
inline const std::string kTenants = "bluedart:tenants";
inline const std::string kLastServed = "bluedart:last_served";
inline const std::string kQueued = "bluedart:queued";
inline const std::string kSequence = "bluedart:sequence";
inline const std::string kWake = "bluedart:wake";
/// Channel on which the id of every job whose state or stage changed is published.
inline const std::string kChangedChannel = "bluedart:changed";
inline std::string tenant_queue_key(const std::string& owner) {
  return "bluedart:tenant_queue:" + owner;
}
inline std::string active_key(const std::string& owner) { return "bluedart:active:" + owner; }
inline std::string listing_key(const std::string& owner) { return "bluedart:jobs:" + owner; }
/// Owner names have no ':' (auth.h), so owner and key cannot run into each other.
inline std::string idempotency_key(const std::string& owner, const std::string& key) {
  return "bluedart:idempotency:" + owner + ":" + key;
}
inline std::string job_key(const std::string& id) { return "bluedart:job:" + id; }
inline std::string upload_key(const std::string& id) { return "bluedart:upload:" + id; }
inline std::string output_key(const std::string& id) { return "bluedart:output:" + id; }
inline std::string gone_key(const std::string& id) { return "bluedart:gone:" + id; }
/// How much longer than the job hash the tombstone lives.
inline constexpr std::chrono::milliseconds kTombstoneExtra{std::chrono::hours(24)};
/// Listing entries kept per owner (the oldest beyond are dropped at submit).
inline constexpr int kListingCap = 100'000;
/// Wake tokens kept (more than any worker count needs).
inline constexpr int kWakeTokens = 256;

/// POST. KEYS: job, upload, tenant_queue, tenants, queued, active, listing, sequence,
/// idempotency, wake. ARGV: id, upload bytes, doc JSON, accepted_ms, owner, max_active (0: no
/// limit), fingerprint ("" without an Idempotency-Key), listing cap, wake tokens, "1" when the
/// queue is full. Returns {"replay", id} or {"mismatch", id} for a used key, {"full", ""} when
/// the queue is full, {"limit", active} at the owner's limit, else {"queued", sequence}. One script, so that two nodes given the same key at once
/// make one job, and the limit cannot be overrun between check and write.
inline const std::string kSubmitScript = R"lua(
if ARGV[7] ~= '' then
  local prior = redis.call('GET', KEYS[9])
  if prior then
    local space = string.find(prior, ' ', 1, true)
    local id = string.sub(prior, space + 1)
    if string.sub(prior, 1, space - 1) == ARGV[7] then return {'replay', id} end
    return {'mismatch', id}
  end
end
if ARGV[10] == '1' then return {'full', ''} end
local max_active = tonumber(ARGV[6])
local active = tonumber(redis.call('GET', KEYS[6]) or '0')
if max_active > 0 and active >= max_active then return {'limit', tostring(active)} end
redis.call('SET', KEYS[2], ARGV[2])
local idempotency = ''
if ARGV[7] ~= '' then
  idempotency = KEYS[9]
  redis.call('SET', KEYS[9], ARGV[7] .. ' ' .. ARGV[1])
end
redis.call('HSET', KEYS[1], 'state', 'queued', 'stage', 'queued', 'progress', '0', 'doc', ARGV[3],
           'accepted_ms', ARGV[4], 'owner', ARGV[5], 'idempotency', idempotency)
redis.call('RPUSH', KEYS[3], ARGV[1])
redis.call('ZADD', KEYS[4], 0, ARGV[5])
redis.call('INCR', KEYS[5])
redis.call('INCR', KEYS[6])
local sequence = redis.call('INCR', KEYS[8])
redis.call('ZADD', KEYS[7], sequence, ARGV[1])
redis.call('ZREMRANGEBYRANK', KEYS[7], 0, -(tonumber(ARGV[8]) + 1))
redis.call('RPUSH', KEYS[10], '1')
redis.call('LTRIM', KEYS[10], -tonumber(ARGV[9]), -1)
return {'queued', tostring(sequence)}
)lua";

/// A worker takes its next job. KEYS: queue, tenants, queued, last_served. ARGV: group,
/// consumer. An entry in the stream never delivered (left by an older version) comes first;
/// else the first owner after the one served last (name order, wrapping) gives its oldest
/// queued job (cancelled ones are dropped), and the job is added to the stream and read by
/// this consumer in the same step: it is pending for this worker at once, so a worker that
/// dies from here on leaves it to XAUTOCLAIM. Returns the XREADGROUP reply, or nil.
inline const std::string kTakeScript = R"lua(
local fresh = redis.call('XREADGROUP', 'GROUP', ARGV[1], ARGV[2], 'COUNT', '1', 'STREAMS',
                         KEYS[1], '>')
if fresh then return fresh end
for _ = 1, 100 do
  local last = redis.call('GET', KEYS[4])
  local next_owner = {}
  if last then
    next_owner = redis.call('ZRANGE', KEYS[2], '(' .. last, '+', 'BYLEX', 'LIMIT', 0, 1)
  end
  if #next_owner == 0 then
    next_owner = redis.call('ZRANGE', KEYS[2], '-', '+', 'BYLEX', 'LIMIT', 0, 1)
  end
  if #next_owner == 0 then return false end
  local owner = next_owner[1]
  redis.call('SET', KEYS[4], owner)
  local owned = 'bluedart:tenant_queue:' .. owner
  local id = redis.call('LPOP', owned)
  if redis.call('LLEN', owned) == 0 then redis.call('ZREM', KEYS[2], owner) end
  if id then
    local job = 'bluedart:job:' .. id
    if redis.call('HGET', job, 'state') == 'queued' and redis.call('HGET', job, 'taken') ~= '1' then
      redis.call('HSET', job, 'taken', '1')
      if tonumber(redis.call('GET', KEYS[3]) or '0') > 0 then redis.call('DECR', KEYS[3]) end
      redis.call('XADD', KEYS[1], '*', 'job', id)
      return redis.call('XREADGROUP', 'GROUP', ARGV[1], ARGV[2], 'COUNT', '1', 'STREAMS',
                        KEYS[1], '>')
    end
  end
end
return false
)lua";

/// Queue figures for the pinger. KEYS: tenants, queued. Returns {queued, accepted_ms of the
/// oldest job at the head of an owner's queue (0: none)}; reads one job per owner.
inline const std::string kQueueFiguresScript = R"lua(
local oldest = 0
for _, owner in ipairs(redis.call('ZRANGE', KEYS[1], 0, 9999)) do
  local id = redis.call('LINDEX', 'bluedart:tenant_queue:' .. owner, 0)
  if id then
    local accepted = tonumber(redis.call('HGET', 'bluedart:job:' .. id, 'accepted_ms') or '0')
    if accepted > 0 and (oldest == 0 or accepted < oldest) then oldest = accepted end
  end
end
return {tonumber(redis.call('GET', KEYS[2]) or '0'), oldest}
)lua";

/// DELETE. KEYS: job, upload, gone, queued. ARGV: now_ms, error JSON, ttl_ms,
/// tombstone_ttl_ms, id, owner. Returns "missing" (also for another owner's job), "cancelled"
/// (was queued: ended now), "cancelling" (running: the flag is set for its worker) or the
/// terminal state it already had.
inline const std::string kCancelScript = R"lua(
local state = redis.call('HGET', KEYS[1], 'state')
local owner = redis.call('HGET', KEYS[1], 'owner') or ''
if not state or owner ~= ARGV[6] then return 'missing' end
if state == 'queued' then
  redis.call('HSET', KEYS[1], 'state', 'cancelled', 'finished_ms', ARGV[1], 'error', ARGV[2])
  redis.call('PEXPIRE', KEYS[1], ARGV[3])
  redis.call('DEL', KEYS[2])
  redis.call('SET', KEYS[3], owner, 'PX', ARGV[4])
  if redis.call('HGET', KEYS[1], 'taken') ~= '1' and
     tonumber(redis.call('GET', KEYS[4]) or '0') > 0 then
    redis.call('DECR', KEYS[4])
  end
  local active = 'bluedart:active:' .. owner
  if tonumber(redis.call('GET', active) or '0') > 0 then redis.call('DECR', active) end
  local idempotency = redis.call('HGET', KEYS[1], 'idempotency')
  if idempotency and idempotency ~= '' then redis.call('PEXPIRE', idempotency, ARGV[3]) end
  redis.call('PUBLISH', 'bluedart:changed', ARGV[5])
  return 'cancelled'
end
if state == 'running' then
  redis.call('HSET', KEYS[1], 'cancel', '1')
  return 'cancelling'
end
return state
)lua";

/// A worker starts a job. KEYS: job. ARGV: now_ms, worker name, attempt number, id.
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
redis.call('PUBLISH', 'bluedart:changed', ARGV[4])
return 'run'
)lua";

/// A job ends. KEYS: job, output, upload, gone, queue. ARGV: state, finished_ms, error JSON
/// (or ""), doc JSON, stage, progress, ttl_ms, tombstone_ttl_ms, group, entry id, output bytes
/// (or ""), job id (published on kChangedChannel). Only a queued or running job changes (a
/// second worker that ran a claimed job again finds it ended): then the owner's active count
/// drops, and the Idempotency-Key expires with the hash. The entry is acknowledged and deleted
/// either way. Returns the state before.
inline const std::string kFinishScript = R"lua(
local state = redis.call('HGET', KEYS[1], 'state')
if state == 'queued' or state == 'running' then
  redis.call('HSET', KEYS[1], 'state', ARGV[1], 'finished_ms', ARGV[2], 'error', ARGV[3],
             'doc', ARGV[4], 'stage', ARGV[5], 'progress', ARGV[6])
  redis.call('PEXPIRE', KEYS[1], ARGV[7])
  if ARGV[11] ~= '' then redis.call('SET', KEYS[2], ARGV[11], 'PX', ARGV[7]) end
  local owner = redis.call('HGET', KEYS[1], 'owner') or ''
  redis.call('SET', KEYS[4], owner, 'PX', ARGV[8])
  local active = 'bluedart:active:' .. owner
  if tonumber(redis.call('GET', active) or '0') > 0 then redis.call('DECR', active) end
  local idempotency = redis.call('HGET', KEYS[1], 'idempotency')
  if idempotency and idempotency ~= '' then redis.call('PEXPIRE', idempotency, ARGV[7]) end
  redis.call('PUBLISH', 'bluedart:changed', ARGV[12])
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
