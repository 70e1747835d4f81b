#include "insitu/wire.hpp"

#include <cstring>
#include <string>

#include "base/error.hpp"

namespace pyrobed::insitu {

namespace {

constexpr std::size_t padded(std::size_t n) {
    return (n + 7) / 8 * 8;
}

std::size_t column_bytes(const Column& c) {
    return std::visit([](const auto& v) { return v.size() * sizeof(v[0]); }, c);
}

} // namespace

std::vector<std::byte> encode_batch(const RecordBatch& b, bool empty_copy) {
    const RecordKind& kind = b.kind();
    MessageHeader h;
    h.type = MessageType::batch;
    h.kind = static_cast<std::int32_t>(b.kind_id());
    h.source = b.source();
    h.step = b.step();
    h.time = b.time();
    h.rows = empty_copy ? 0 : b.size();
    h.layout_hash = kind.layout_hash();
    if (!empty_copy)
        for (const Column& c : b.columns()) h.payload_bytes += padded(column_bytes(c));
    std::vector<std::byte> out(padded(sizeof(MessageHeader)) + h.payload_bytes);
    std::memcpy(out.data(), &h, sizeof(h));
    if (empty_copy) return out;
    std::size_t at = padded(sizeof(MessageHeader));
    for (const Column& c : b.columns()) {
        std::visit(
            [&](const auto& v) {
                if (!v.empty()) std::memcpy(out.data() + at, v.data(), v.size() * sizeof(v[0]));
            },
            c);
        at += padded(column_bytes(c));
    }
    return out;
}

std::vector<std::byte> encode_control(MessageType type, int source, std::int64_t step,
                                      std::span<const std::byte> payload) {
    MessageHeader h;
    h.type = type;
    h.source = source;
    h.step = step;
    h.payload_bytes = payload.size();
    std::vector<std::byte> out(padded(sizeof(MessageHeader)) + payload.size());
    std::memcpy(out.data(), &h, sizeof(h));
    if (!payload.empty())
        std::memcpy(out.data() + padded(sizeof(MessageHeader)), payload.data(), payload.size());
    return out;
}

MessageHeader decode_header(std::span<const std::byte> msg) {
    MessageHeader h;
    if (msg.size() < padded(sizeof(MessageHeader)))
        throw InputError("in-situ message of " + std::to_string(msg.size()) +
                         " bytes is shorter than its header");
    std::memcpy(&h, msg.data(), sizeof(h));
    if (h.magic != MessageHeader{}.magic) throw InputError("in-situ message: bad magic number");
    if (h.payload_bytes != msg.size() - padded(sizeof(MessageHeader)))
        throw InputError("in-situ message: payload size " + std::to_string(h.payload_bytes) +
                         " does not match the message size " + std::to_string(msg.size()));
    return h;
}

std::span<const std::byte> message_payload(std::span<const std::byte> msg) {
    return msg.subspan(padded(sizeof(MessageHeader)));
}

RecordBatch decode_batch(std::span<const std::byte> msg) {
    const MessageHeader h = decode_header(msg);
    if (h.type != MessageType::batch) throw InputError("in-situ message is not a record batch");
    if (h.kind < 0 || h.kind >= kind_count)
        throw InputError("in-situ message: unknown record kind " + std::to_string(h.kind));
    const auto id = static_cast<KindId>(h.kind);
    const RecordKind& kind = record_kind(id);
    if (h.layout_hash != kind.layout_hash())
        throw InputError("in-situ message: record kind '" + kind.name +
                         "' has a different field layout on the sender");
    std::uint64_t expected = 0;
    if (h.rows <= h.payload_bytes) // every row has at least one byte: guards the products below
        for (const FieldSpec& f : kind.fields)
            expected +=
                padded(h.rows * static_cast<std::uint64_t>(f.components) * field_type_size(f.type));
    if (h.rows > h.payload_bytes || expected != h.payload_bytes)
        throw InputError("in-situ message: batch of kind '" + kind.name + "' with " +
                         std::to_string(h.rows) + " rows has " + std::to_string(h.payload_bytes) +
                         " payload bytes, expected " + std::to_string(expected));
    RecordBatch b(id, h.step, h.time, h.source, static_cast<std::size_t>(h.rows));
    std::size_t at = padded(sizeof(MessageHeader));
    for (Column& c : b.columns()) {
        const std::size_t n = column_bytes(c);
        if (at + padded(n) > msg.size())
            throw InputError("in-situ message: batch of kind '" + kind.name + "' is truncated");
        std::visit(
            [&](auto& v) {
                if (!v.empty()) std::memcpy(v.data(), msg.data() + at, n);
            },
            c);
        at += padded(n);
    }
    if (at != msg.size())
        throw InputError("in-situ message: batch of kind '" + kind.name + "' has trailing bytes");
    return b;
}

} // namespace pyrobed::insitu
