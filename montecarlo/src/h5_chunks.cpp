// The HDF5 layer (h5.hpp): chunks as stored, for writers that filter chunks themselves (off the
// serial writer stage) and for copying chunks between files without decoding them.
#include "h5_detail.hpp"

#include <H5Zpublic.h>

#include <algorithm>

namespace navmc::mc::h5 {

using namespace detail;

namespace {

// Byte order of a stored type: compounds are little-endian when every member is.
bool little_endian_type(hid_t type) {
  switch (H5Tget_class(type)) {
    case H5T_INTEGER:
    case H5T_FLOAT: return H5Tget_size(type) == 1 || H5Tget_order(type) == H5T_ORDER_LE;
    case H5T_STRING: return true;  // bytes
    case H5T_COMPOUND: {
      const int n = H5Tget_nmembers(type);
      for (int i = 0; i < n; ++i) {
        Id m = own(H5Tget_member_type(type, static_cast<unsigned>(i)), "compound member type");
        if (!little_endian_type(m.get())) return false;
      }
      return true;
    }
    default: return false;
  }
}

}  // namespace

ChunkLayout chunk_layout(const Id& dataset) {
  QuietErrors q;
  ChunkLayout l;
  Id space = own(H5Dget_space(dataset.get()), "dataset space");
  l.dims = extent_of(space.get());
  l.chunk = chunk_shape(dataset);
  if (l.chunk.empty()) fail("chunk layout: dataset is not chunked");
  Id type = own(H5Dget_type(dataset.get()), "dataset type");
  l.element_size = H5Tget_size(type.get());
  l.little_endian = little_endian_type(type.get());
  Id dcpl = own(H5Dget_create_plist(dataset.get()), "dataset creation properties");
  l.fill.assign(l.element_size, 0);
  H5D_fill_value_t defined{};
  check(H5Pfill_value_defined(dcpl.get(), &defined), "fill value defined");
  if (defined != H5D_FILL_VALUE_UNDEFINED)
    check(H5Pget_fill_value(dcpl.get(), type.get(), l.fill.data()), "read fill value");
  const int n = H5Pget_nfilters(dcpl.get());
  for (int i = 0; i < n; ++i) {
    unsigned flags = 0, cd[8] = {}, config = 0;
    std::size_t ncd = 8;
    char name[64] = {};
    const H5Z_filter_t f = H5Pget_filter2(dcpl.get(), static_cast<unsigned>(i), &flags, &ncd, cd, sizeof name, name,
                                          &config);
    // Shuffle must come first, deflate after it: the only pipeline the encoder reproduces.
    if (f == H5Z_FILTER_SHUFFLE && i == 0) l.shuffle = true;
    else if (f == H5Z_FILTER_DEFLATE && ncd >= 1 && l.deflate == 0) l.deflate = static_cast<int>(cd[0]);
    else l.other_filters = true;
  }
  return l;
}

void write_chunk(const Id& dataset, const std::vector<hsize_t>& offset, std::uint32_t filter_mask,
                 const void* bytes, std::size_t size) {
  QuietErrors q;
  check(H5Dwrite_chunk(dataset.get(), H5P_DEFAULT, filter_mask, offset.data(), size, bytes), "write chunk");
}

bool read_chunk_at(const Id& dataset, const std::vector<hsize_t>& offset, StoredChunk& out) {
  QuietErrors q;
  // The size from H5Dget_chunk_storage_size: with HDF5 1.10.8, sizing the buffer from
  // H5Dget_chunk_info_by_coord instead corrupted the heap merging ci-consistency's shards.
  hsize_t size = 0;
  if (H5Dget_chunk_storage_size(dataset.get(), offset.data(), &size) < 0 || size == 0) return false;
  out.offset = offset;
  out.bytes.resize(static_cast<std::size_t>(size));
  std::uint32_t m = 0;
  check(H5Dread_chunk(dataset.get(), H5P_DEFAULT, offset.data(), &m, out.bytes.data()), "read chunk");
  out.filter_mask = m;
  return true;
}

}  // namespace navmc::mc::h5
