// MCAP's constants (mcap.dev/spec): magic, opcodes, the footer's size.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace ndtloc::io::mcap {

inline constexpr std::array<std::uint8_t, 8> kMagic{0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Op : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kAttachment = 0x09, kAttachmentIndex = 0x0A, kStatistics = 0x0B,
  kMetadata = 0x0C, kMetadataIndex = 0x0D, kSummaryOffset = 0x0E, kDataEnd = 0x0F,
};

inline constexpr std::size_t kRecordPrefix = 1 + 8;              // opcode, content length
inline constexpr std::size_t kFooterContent = 8 + 8 + 4;         // summary_start, summary_offset_start, crc
inline constexpr std::size_t kFooterRecord = kRecordPrefix + kFooterContent;

}  // namespace ndtloc::io::mcap
