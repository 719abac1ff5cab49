#include "io/pcd.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <string_view>

#include <Eigen/Dense>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/text_scan.h"

namespace bodies {
namespace {

// One FIELDS entry with its SIZE, TYPE and COUNT.
struct PcdField {
  std::string name;
  int size = 4;
  char type = 'F';  // F float, U unsigned, I signed
  int count = 1;
  std::size_t bytes() const {
    return static_cast<std::size_t>(size) * static_cast<std::size_t>(count);
  }
};

struct PcdHeader {
  std::vector<PcdField> fields;
  int width = 0;
  int height = 0;
  long points = -1;
  std::string data;
  std::size_t data_offset = 0;  // first byte after the DATA line
};

// LZF (liblzf): a control byte below 32 starts a run of ctrl + 1 literal bytes; otherwise its
// top 3 bits are a length (7: add the next byte) and, with the following byte, a 13-bit back
// offset; the match copies length + 2 bytes from (offset + 1) bytes back.
constexpr int kLzfMaxLiteral = 32;
constexpr std::size_t kLzfMaxOffset = 8192;
constexpr std::size_t kLzfMaxMatch = 7 + 255 + 2;
constexpr int kLzfHashBits = 14;
// The most raw bytes one compressed byte can stand for: a 3-byte match copies kLzfMaxMatch bytes.
constexpr std::size_t kLzfMaxExpansion = kLzfMaxMatch / 3 + 1;
// Bytes an ascii point takes at least: a line of one character and its newline. A point really
// needs more ("0 0 0\n"), but a looser bound leaves a short file to the per-line errors.
constexpr std::size_t kMinAsciiPointBytes = 2;

std::uint32_t LoadLe32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

void StoreLe32(std::uint32_t value, std::uint8_t* p) {
  for (int k = 0; k < 4; ++k) p[k] = static_cast<std::uint8_t>(value >> (8 * k));
}

float FloatFromBits(std::uint32_t bits) {
  float value = 0;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

std::uint32_t BitsFromFloat(float value) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

// A little-endian value of `field` at `p` as a double.
double LoadValue(const PcdField& field, const std::uint8_t* p) {
  std::uint64_t bits = 0;
  for (int k = 0; k < field.size; ++k) bits |= static_cast<std::uint64_t>(p[k]) << (8 * k);
  if (field.type == 'F') {
    if (field.size == 4) return FloatFromBits(static_cast<std::uint32_t>(bits));
    double value = 0;
    std::memcpy(&value, &bits, sizeof value);
    return value;
  }
  if (field.type == 'U') return static_cast<double>(bits);
  const int shift = 64 - 8 * field.size;  // sign-extend
  return static_cast<double>(static_cast<std::int64_t>(bits << shift) >> shift);
}

Rgb8 ColourFromPacked(std::uint32_t packed) {
  return {static_cast<std::uint8_t>(packed >> 16), static_cast<std::uint8_t>(packed >> 8),
          static_cast<std::uint8_t>(packed)};
}

std::uint32_t PackedFromColour(const Rgb8& c) {
  return static_cast<std::uint32_t>(c[0]) << 16 | static_cast<std::uint32_t>(c[1]) << 8 | c[2];
}

bool ParseLong(std::string_view token, long& value) {
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && end == token.data() + token.size();
}

PcdHeader ParseHeader(const std::string& path, const std::string& text) {
  PcdHeader header;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  std::size_t at = 0;
  long line_number = 0;
  while (header.data.empty()) {
    if (at >= text.size()) ThrowInputError(path, "header ends without a DATA line");
    const std::size_t end = text.find('\n', at);
    std::string_view line(text.data() + at, (end == std::string::npos ? text.size() : end) - at);
    at = end == std::string::npos ? text.size() : end + 1;
    ++line_number;
    std::string_view rest = line;
    const std::string_view key = NextToken(rest);
    if (key.empty() || key[0] == '#' || key == "VERSION" || key == "VIEWPOINT") continue;
    std::vector<std::string_view> values;
    for (std::string_view t = NextToken(rest); !t.empty(); t = NextToken(rest)) values.push_back(t);
    if (values.empty()) ThrowInputError(path, "header line without values", line_number);
    const auto integers = [&](std::vector<int>& out) {
      for (const std::string_view v : values) {
        int n = 0;
        if (!ParseInt(v, n) || n <= 0)
          ThrowInputError(path, std::string(key) + " needs positive integers", line_number);
        out.push_back(n);
      }
    };
    if (key == "FIELDS" || key == "COLUMNS") {
      for (const std::string_view v : values) header.fields.push_back({std::string(v)});
    } else if (key == "SIZE") {
      integers(sizes);
    } else if (key == "COUNT") {
      integers(counts);
    } else if (key == "TYPE") {
      for (const std::string_view v : values) {
        if (v.size() != 1 || (v[0] != 'F' && v[0] != 'U' && v[0] != 'I'))
          ThrowInputError(path, "TYPE must be F, U or I", line_number);
        types.push_back(v[0]);
      }
    } else if (key == "WIDTH" || key == "HEIGHT") {
      std::vector<int> n;
      integers(n);
      (key == "WIDTH" ? header.width : header.height) = n[0];
    } else if (key == "POINTS") {
      if (!ParseLong(values[0], header.points) || header.points < 0)
        ThrowInputError(path, "POINTS must be a count", line_number);
    } else if (key == "DATA") {
      header.data = std::string(values[0]);
    } else {
      ThrowInputError(path, "unknown header key '" + std::string(key) + "'", line_number);
    }
  }
  header.data_offset = at;
  const std::size_t n = header.fields.size();
  if (n == 0) ThrowInputError(path, "header has no FIELDS");
  if (counts.empty()) counts.assign(n, 1);
  if (sizes.size() != n || types.size() != n || counts.size() != n)
    ThrowInputError(path, "FIELDS, SIZE, TYPE and COUNT differ in length");
  for (std::size_t f = 0; f < n; ++f) {
    PcdField& field = header.fields[f];
    field.size = sizes[f];
    field.type = types[f];
    field.count = counts[f];
    const bool known = field.type == 'F' ? (field.size == 4 || field.size == 8)
                                         : (field.size == 1 || field.size == 2 || field.size == 4 ||
                                            field.size == 8);
    if (!known) {
      ThrowInputError(path, "field '" + field.name + "' has an unsupported SIZE " +
                                std::to_string(field.size) + " for TYPE " + field.type);
    }
  }
  if (header.width <= 0 || header.height <= 0) ThrowInputError(path, "missing WIDTH or HEIGHT");
  const long expected = static_cast<long>(header.width) * header.height;
  if (header.points < 0) header.points = expected;
  if (header.points != expected) {
    ThrowInputError(path, "POINTS " + std::to_string(header.points) + " is not WIDTH x HEIGHT " +
                              std::to_string(expected));
  }
  return header;
}

int FindField(const PcdHeader& header, const char* name) {
  for (std::size_t f = 0; f < header.fields.size(); ++f)
    if (header.fields[f].name == name) return static_cast<int>(f);
  return -1;
}

float ParseAsciiFloat(const std::string& path, long line, std::string_view token) {
  float value = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size()) {
    if (token == "nan" || token == "NaN" || token == "-nan") return NAN;
    ThrowInputError(path, "not a number: '" + std::string(token) + "'", line);
  }
  return value;
}

// Packed colour of an ascii token: the bits of a float (TYPE F) or an integer (U, I).
std::uint32_t ParseAsciiColour(const std::string& path, long line, std::string_view token,
                               char type) {
  if (type == 'F') return BitsFromFloat(ParseAsciiFloat(path, line, token));
  unsigned long long value = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size())
    ThrowInputError(path, "not a colour integer: '" + std::string(token) + "'", line);
  return static_cast<std::uint32_t>(value);
}

void ReadAscii(const std::string& path, const std::string& text, const PcdHeader& header,
               int colour_field, PointCloud& cloud) {
  // Token index of each field's first element on a point's line.
  std::vector<std::size_t> first_token;
  std::size_t tokens_per_point = 0;
  for (const PcdField& field : header.fields) {
    first_token.push_back(tokens_per_point);
    tokens_per_point += static_cast<std::size_t>(field.count);
  }
  const std::size_t fx = first_token[static_cast<std::size_t>(FindField(header, "x"))];
  const std::size_t fy = first_token[static_cast<std::size_t>(FindField(header, "y"))];
  const std::size_t fz = first_token[static_cast<std::size_t>(FindField(header, "z"))];
  // Each value takes at least two bytes ("0 "): a point of more values cannot be there.
  if (tokens_per_point > (text.size() - header.data_offset + 1) / 2)
    ThrowInputError(path, "DATA ascii is too short for one point of " +
                              std::to_string(tokens_per_point) + " values");
  std::vector<std::string_view> tokens(tokens_per_point);
  std::size_t at = header.data_offset;
  // Header lines come first: count them so that errors name the file's own line numbers.
  long line_number = 1;
  for (std::size_t k = 0; k < header.data_offset; ++k) line_number += text[k] == '\n';
  std::size_t point = 0;
  for (; at < text.size() && point < cloud.points.size(); ++line_number) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    std::string_view rest(text.data() + at, end - at);
    at = end + 1;
    std::size_t n = 0;
    for (std::string_view t = NextToken(rest); !t.empty(); t = NextToken(rest)) {
      if (n >= tokens_per_point)
        ThrowInputError(path, "more values than the fields need", line_number);
      tokens[n++] = t;
    }
    if (n == 0) continue;
    if (n < tokens_per_point) {
      ThrowInputError(
          path, std::to_string(n) + " values, the fields need " + std::to_string(tokens_per_point),
          line_number);
    }
    cloud.points[point] = {ParseAsciiFloat(path, line_number, tokens[fx]),
                           ParseAsciiFloat(path, line_number, tokens[fy]),
                           ParseAsciiFloat(path, line_number, tokens[fz])};
    if (colour_field >= 0) {
      const PcdField& field = header.fields[static_cast<std::size_t>(colour_field)];
      cloud.colours[point] = ColourFromPacked(ParseAsciiColour(
          path, line_number, tokens[first_token[static_cast<std::size_t>(colour_field)]],
          field.type));
    }
    ++point;
  }
  if (point != cloud.points.size()) {
    ThrowInputError(path, "DATA ascii has " + std::to_string(point) + " points, the header says " +
                              std::to_string(cloud.points.size()));
  }
}

// Binary data, either point-major (binary: one record per point) or field-major
// (binary_compressed once decompressed: all values of a field, then the next field).
void ReadBinary(const std::uint8_t* data, const PcdHeader& header, bool field_major,
                int colour_field, PointCloud& cloud) {
  const std::size_t n = cloud.points.size();
  std::size_t record = 0;
  for (const PcdField& field : header.fields) record += static_cast<std::size_t>(field.bytes());
  // Where element 0 of field f of point i is: start[f] + i * stride[f].
  std::vector<std::size_t> start, stride;
  std::size_t offset = 0;
  for (const PcdField& field : header.fields) {
    start.push_back(offset);
    stride.push_back(field_major ? static_cast<std::size_t>(field.bytes()) : record);
    offset += field_major ? n * static_cast<std::size_t>(field.bytes())
                          : static_cast<std::size_t>(field.bytes());
  }
  const auto at = [&](int f, std::size_t i) {
    const auto k = static_cast<std::size_t>(f);
    return data + start[k] + i * stride[k];
  };
  const int fx = FindField(header, "x");
  const int fy = FindField(header, "y");
  const int fz = FindField(header, "z");
  const PcdField& field_x = header.fields[static_cast<std::size_t>(fx)];
  const PcdField& field_y = header.fields[static_cast<std::size_t>(fy)];
  const PcdField& field_z = header.fields[static_cast<std::size_t>(fz)];
  for (std::size_t i = 0; i < n; ++i) {
    cloud.points[i] = {static_cast<float>(LoadValue(field_x, at(fx, i))),
                       static_cast<float>(LoadValue(field_y, at(fy, i))),
                       static_cast<float>(LoadValue(field_z, at(fz, i)))};
    if (colour_field >= 0) cloud.colours[i] = ColourFromPacked(LoadLe32(at(colour_field, i)));
  }
}

}  // namespace

bool LzfDecompress(const std::uint8_t* in, std::size_t in_size, std::size_t raw_size,
                   std::vector<std::uint8_t>& out) {
  out.resize(raw_size);
  std::size_t ip = 0;
  std::size_t op = 0;
  while (ip < in_size) {
    const std::size_t ctrl = in[ip++];
    if (ctrl < static_cast<std::size_t>(kLzfMaxLiteral)) {
      const std::size_t length = ctrl + 1;
      if (ip + length > in_size || op + length > raw_size) return false;
      std::memcpy(out.data() + op, in + ip, length);
      ip += length;
      op += length;
      continue;
    }
    std::size_t length = ctrl >> 5;
    if (length == 7) {
      if (ip >= in_size) return false;
      length += in[ip++];
    }
    length += 2;
    if (ip >= in_size) return false;
    const std::size_t back = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
    if (back > op || op + length > raw_size) return false;
    // Byte by byte: the source may overlap what this match writes (a run).
    for (std::size_t k = 0; k < length; ++k, ++op) out[op] = out[op - back];
  }
  return op == raw_size;
}

std::vector<std::uint8_t> LzfCompress(const std::vector<std::uint8_t>& raw) {
  std::vector<std::uint8_t> out;
  out.reserve(raw.size() + raw.size() / kLzfMaxLiteral + 1);
  const std::size_t n = raw.size();
  std::vector<std::size_t> last(std::size_t{1} << kLzfHashBits, std::numeric_limits<size_t>::max());
  std::size_t literal_start = 0;
  const auto flush_literals = [&](std::size_t end) {
    while (literal_start < end) {
      const std::size_t run =
          std::min(end - literal_start, static_cast<std::size_t>(kLzfMaxLiteral));
      out.push_back(static_cast<std::uint8_t>(run - 1));
      out.insert(out.end(), raw.begin() + static_cast<std::ptrdiff_t>(literal_start),
                 raw.begin() + static_cast<std::ptrdiff_t>(literal_start + run));
      literal_start += run;
    }
  };
  std::size_t i = 0;
  while (i + 2 < n) {
    const std::uint32_t key = static_cast<std::uint32_t>(raw[i]) << 16 |
                              static_cast<std::uint32_t>(raw[i + 1]) << 8 | raw[i + 2];
    const std::size_t slot = (key * 2654435761u) >> (32 - kLzfHashBits);
    const std::size_t ref = last[slot];
    last[slot] = i;
    if (ref == std::numeric_limits<size_t>::max() || i - ref > kLzfMaxOffset ||
        std::memcmp(&raw[ref], &raw[i], 3) != 0) {
      ++i;
      continue;
    }
    const std::size_t max_length = std::min(kLzfMaxMatch, n - i);
    std::size_t length = 3;
    while (length < max_length && raw[ref + length] == raw[i + length]) ++length;
    flush_literals(i);
    const std::size_t back = i - ref - 1;
    const std::size_t coded = length - 2;
    if (coded < 7) {
      out.push_back(static_cast<std::uint8_t>(coded << 5 | back >> 8));
    } else {
      out.push_back(static_cast<std::uint8_t>(7 << 5 | back >> 8));
      out.push_back(static_cast<std::uint8_t>(coded - 7));
    }
    out.push_back(static_cast<std::uint8_t>(back & 0xff));
    i += length;
    literal_start = i;
  }
  flush_literals(n);
  return out;
}

PointCloud ReadPcd(const std::string& path) {
  const std::string text = ReadWholeFile(path);
  const PcdHeader header = ParseHeader(path, text);
  for (const char* name : {"x", "y", "z"}) {
    const int f = FindField(header, name);
    if (f < 0) ThrowInputError(path, std::string("no field '") + name + "' (needs x y z)");
    const PcdField& field = header.fields[static_cast<std::size_t>(f)];
    if (field.type != 'F' || field.count != 1)
      ThrowInputError(path, std::string("field '") + name + "' must be one float");
  }
  int colour_field = FindField(header, "rgb");
  if (colour_field < 0) colour_field = FindField(header, "rgba");
  if (colour_field >= 0) {
    const PcdField& field = header.fields[static_cast<std::size_t>(colour_field)];
    if (field.size != 4 || field.count != 1)
      ThrowInputError(path, "field '" + field.name + "' must be one 4-byte value");
  }
  const auto n = static_cast<std::size_t>(header.points);
  std::size_t record = 0;
  for (const PcdField& field : header.fields) record += field.bytes();
  const auto* data = reinterpret_cast<const std::uint8_t*>(text.data()) + header.data_offset;
  const std::size_t available = text.size() - header.data_offset;
  // The data's size is checked before the points are allocated (a 60-byte header may claim 10^10
  // of them), by division: n * record may overflow.
  const std::string points = std::to_string(n) + " points of " + std::to_string(record) + " bytes";
  std::vector<std::uint8_t> raw;  // binary_compressed, decompressed
  if (header.data == "ascii") {
    if (n > (available + 1) / kMinAsciiPointBytes) {
      ThrowInputError(path, "DATA ascii has " + std::to_string(available) + " bytes, too few for " +
                                std::to_string(n) + " points");
    }
  } else if (header.data == "binary") {
    if (n > available / record) {
      ThrowInputError(
          path, "DATA binary has " + std::to_string(available) + " bytes, too few for " + points);
    }
  } else if (header.data == "binary_compressed") {
    if (available < 8) ThrowInputError(path, "DATA binary_compressed without its sizes");
    const std::size_t compressed = LoadLe32(data);
    const std::size_t raw_size = LoadLe32(data + 4);
    if (raw_size % record != 0 || raw_size / record != n) {
      ThrowInputError(
          path, "binary_compressed raw size " + std::to_string(raw_size) + " is not " + points);
    }
    if (compressed > available - 8) ThrowInputError(path, "binary_compressed data is truncated");
    if (raw_size / kLzfMaxExpansion > compressed ||
        !LzfDecompress(data + 8, compressed, raw_size, raw))
      ThrowInputError(path, "binary_compressed data is corrupt (LZF)");
  } else {
    ThrowInputError(path, "unknown DATA '" + header.data + "'");
  }
  PointCloud cloud;
  cloud.width = header.width;
  cloud.height = header.height;
  cloud.points.resize(n);
  if (colour_field >= 0) cloud.colours.resize(n);
  if (header.data == "ascii") {
    ReadAscii(path, text, header, colour_field, cloud);
  } else if (header.data == "binary") {
    ReadBinary(data, header, /*field_major=*/false, colour_field, cloud);
  } else {
    ReadBinary(raw.data(), header, /*field_major=*/true, colour_field, cloud);
  }
  return cloud;
}

void WritePcd(const std::string& path, const PointCloud& cloud, PcdEncoding encoding) {
  const std::size_t n = cloud.points.size();
  BODIES_CHECK(n == static_cast<std::size_t>(cloud.width) * static_cast<std::size_t>(cloud.height),
               "cloud size is not width x height");
  BODIES_CHECK(!cloud.has_colour() || cloud.colours.size() == n, "one colour per point");
  const bool colour = cloud.has_colour();
  const int fields = colour ? 4 : 3;
  std::ostringstream header;
  header << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
         << (colour ? "FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
                    : "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n")
         << "WIDTH " << cloud.width << "\nHEIGHT " << cloud.height
         << "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA "
         << (encoding == PcdEncoding::kAscii    ? "ascii"
             : encoding == PcdEncoding::kBinary ? "binary"
                                                : "binary_compressed")
         << "\n";
  std::string bytes = header.str();
  // Value k of point i as raw float bits (the colour is its packed integer as a float's bits).
  const auto bits = [&](std::size_t i, int k) {
    return k < 3 ? BitsFromFloat(cloud.points[i][k]) : PackedFromColour(cloud.colours[i]);
  };
  if (encoding == PcdEncoding::kAscii) {
    std::array<char, 32> buffer{};
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < fields; ++k) {
        const float value = FloatFromBits(bits(i, k));
        if (k > 0) bytes.push_back(' ');
        if (std::isnan(value)) {
          bytes += "nan";
          continue;
        }
        const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
        bytes.append(buffer.data(), result.ptr);
      }
      bytes.push_back('\n');
    }
  } else {
    std::vector<std::uint8_t> raw(n * static_cast<std::size_t>(fields) * 4);
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < fields; ++k) {
        const std::size_t slot = encoding == PcdEncoding::kBinary
                                     ? i * static_cast<std::size_t>(fields) + k
                                     : static_cast<std::size_t>(k) * n + i;
        StoreLe32(bits(i, k), &raw[4 * slot]);
      }
    }
    if (encoding == PcdEncoding::kBinaryCompressed) {
      const std::vector<std::uint8_t> packed = LzfCompress(raw);
      std::array<std::uint8_t, 8> sizes{};
      StoreLe32(static_cast<std::uint32_t>(packed.size()), sizes.data());
      StoreLe32(static_cast<std::uint32_t>(raw.size()), sizes.data() + 4);
      bytes.append(sizes.begin(), sizes.end());
      bytes.append(packed.begin(), packed.end());
    } else {
      bytes.append(raw.begin(), raw.end());
    }
  }
  WriteFileAtomically(path, bytes);
}

CloudIntrinsics EstimateIntrinsics(const PointCloud& cloud, const std::string& source) {
  if (!cloud.organized()) ThrowInputError(source, "cloud is not organized (HEIGHT 1)");
  // Normal equations of [s 1] [f c]^T = pixel for s = x / z (columns) and y / z (rows).
  Eigen::Matrix2d ata_u = Eigen::Matrix2d::Zero(), ata_v = Eigen::Matrix2d::Zero();
  Eigen::Vector2d atb_u = Eigen::Vector2d::Zero(), atb_v = Eigen::Vector2d::Zero();
  CloudIntrinsics result;
  for (int v = 0; v < cloud.height; ++v) {
    for (int u = 0; u < cloud.width; ++u) {
      const Eigen::Vector3f& p = cloud.points[static_cast<std::size_t>(v) * cloud.width + u];
      if (!p.allFinite() || !(p.z() > 0)) continue;
      const Eigen::Vector2d su(p.x() / p.z(), 1.0);
      const Eigen::Vector2d sv(p.y() / p.z(), 1.0);
      ata_u += su * su.transpose();
      atb_u += su * u;
      ata_v += sv * sv.transpose();
      atb_v += sv * v;
      ++result.points;
    }
  }
  constexpr int kMinPoints = 10;
  constexpr double kMinDeterminant = 1e-12;
  if (result.points < kMinPoints || ata_u.determinant() < kMinDeterminant * result.points ||
      ata_v.determinant() < kMinDeterminant * result.points) {
    ThrowInputError(source, "too few finite points to estimate the intrinsics (" +
                                std::to_string(result.points) + ")");
  }
  const Eigen::Vector2d fu = ata_u.ldlt().solve(atb_u);
  const Eigen::Vector2d fv = ata_v.ldlt().solve(atb_v);
  result.fx = fu[0];
  result.cx = fu[1];
  result.fy = fv[0];
  result.cy = fv[1];
  if (!(result.fx > 0 && result.fy > 0))
    ThrowInputError(source, "the points do not fit a pinhole camera (focal length <= 0)");
  double squared = 0;
  for (int v = 0; v < cloud.height; ++v) {
    for (int u = 0; u < cloud.width; ++u) {
      const Eigen::Vector3f& p = cloud.points[static_cast<std::size_t>(v) * cloud.width + u];
      if (!p.allFinite() || !(p.z() > 0)) continue;
      const double du = result.fx * p.x() / p.z() + result.cx - u;
      const double dv = result.fy * p.y() / p.z() + result.cy - v;
      squared += du * du + dv * dv;
    }
  }
  result.rms_px = std::sqrt(squared / (2.0 * result.points));
  return result;
}

void CloudToDepth(const PointCloud& cloud, double depth_scale, Image<std::uint16_t>& depth,
                  Image<Rgb8>* rgb) {
  BODIES_CHECK(depth_scale > 0, "depth scale must be positive");
  depth.Resize(cloud.width, cloud.height);
  constexpr double kMaxUnits = std::numeric_limits<std::uint16_t>::max();
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const double units = std::round(cloud.points[i].z() / depth_scale);
    depth.data()[i] = std::isfinite(units) && units > 0 && units <= kMaxUnits
                          ? static_cast<std::uint16_t>(units)
                          : 0;
  }
  if (rgb != nullptr && cloud.has_colour()) {
    rgb->Resize(cloud.width, cloud.height);
    std::copy(cloud.colours.begin(), cloud.colours.end(), rgb->data());
  }
}

}  // namespace bodies
