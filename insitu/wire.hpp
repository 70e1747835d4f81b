#pragma once
// The wire format of simulation -> analysis messages: a fixed header, then (for batches) each
// column as raw bytes padded to a multiple of 8. Everything is copied with memcpy, so buffers
// need no alignment. All messages of one sender use one MPI tag, so MPI's non-overtaking rule
// keeps batches, state requests and finish in the order they were posted.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "insitu/record.hpp"

namespace pyrobed::insitu {

enum class MessageType : std::uint32_t {
    batch = 1,         // a RecordBatch
    state_request = 2, // collect_state(step): everything before it is to be included
    finish = 3,        // the source sends nothing more
    restore = 4,       // payload: a state blob (simulation rank 0 -> analysis rank 0)
};

inline constexpr int tag_records = 7101; // simulation -> analysis
inline constexpr int tag_reply = 7102;   // analysis rank 0 -> simulation rank 0 (state blob)

struct MessageHeader {
    std::uint32_t magic = 0x50594953; // "PYIS"
    MessageType type = MessageType::batch;
    std::int32_t kind = 0;
    std::int32_t source = 0;
    std::int64_t step = 0;
    double time = 0.0;
    std::uint64_t rows = 0;
    std::uint64_t layout_hash = 0;
    std::uint64_t payload_bytes = 0;
};

/// Header + columns. `empty_copy`: the header alone with rows = 0 (shadow copies, wire.cpp).
std::vector<std::byte> encode_batch(const RecordBatch& b, bool empty_copy = false);
std::vector<std::byte> encode_control(MessageType type, int source, std::int64_t step,
                                      std::span<const std::byte> payload = {});
/// InputError on a short buffer or a bad magic number.
MessageHeader decode_header(std::span<const std::byte> msg);
/// InputError if the buffer does not hold a batch of a known kind with the local layout.
RecordBatch decode_batch(std::span<const std::byte> msg);
/// The payload bytes of a control message.
std::span<const std::byte> message_payload(std::span<const std::byte> msg);

} // namespace pyrobed::insitu
