// Executes a CompositeSchedule over MPI: moves row spans of interval attenuation functions
// between processes and composites them in visibility order. The schedule decides who talks to
// whom; this class only moves and blends data (DIY2's split between plan and communication).
//
// Preconditions (every process, the same values): the same schedule, the same `order`
// (order[position] = rank), images of the same width, bins and channels. Each process passes its
// full-image IAF and the rectangle outside which it is the identity (F = 0, T = 1, D = Tau = 0);
// only that rectangle is ever sent.
//
// All communication is non-blocking and every process posts all its sends of a stage before it
// waits for anything, so no pairing can deadlock, also with synchronous sends
// (SetSynchronousSends, used by a test to prove it). Buffers are kept between stages and calls:
// keep one MpiCompositor per filter or adaptor.
//
// Messages are run-length encoded: only the runs of non-identity pixels of the rectangle travel
// (identity gaps shorter than MinGap pixels are sent as they are, which is harmless: the identity
// changes nothing it is composited with). A transfer travels in pieces of one chunk of rows
// each (about ChunkBytes, on a grid of rows fixed in the image), and each piece is composited as
// soon as it arrives (MPI_Waitany) while the next ones are on their way: the piece just received
// is still in cache when it is composited, and a peer's pieces are received into a ring of
// RingDepth buffers of one chunk each rather than into one buffer of the whole transfer. In
// every chunk a piece is composited as soon as its child is next to the children already
// composited there, behind them or in front of them (the operator is associative). When the rows
// a process keeps lie inside the rows it held (every 2-3 swap stage of a power-of-two group, the
// direct-send stage), the pieces are composited in place into the storage it already holds: its
// own rows are neither copied nor reset (outside its valid rectangle they are the identity
// already). Otherwise its own rows are copied into new storage and only the rest of the new rows
// is set to the identity.
#ifndef rafMpiCompositor_h
#define rafMpiCompositor_h

#include "rafCompositeSchedule.h"
#include "rafFootprint.h"
#include "rafImage.h"

#include <mpi.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace raf
{
/// Rows of the final image that one process holds, with the rectangle outside which they are
/// the identity. `image` is width x rows.size(), row 0 = rows.begin (top-down, as the contract).
struct RafPiece
{
  RowSpan rows;
  PixelRect valid;
  RafImage image;
};

struct CompositeStats
{
  std::uint64_t messagesSent = 0;
  std::uint64_t bytesSent = 0;
  double seconds = 0.0;
};

class MpiCompositor
{
public:
  /// Message tags: stage s of a composite uses stageTag(s) = TagBase + s.
  static constexpr int TagBase = 0x5AF0;
  static int stageTag(int stage) { return TagBase + stage; }
  /// Identity gaps shorter than this (pixels) inside a row are sent rather than cut out.
  static constexpr int MinGap = 8;

  explicit MpiCompositor(MPI_Comm comm);

  /// MPI_Issend instead of MPI_Isend: a send completes only when matched, which turns any
  /// ordering mistake into a hang that the deadlock test catches.
  void SetSynchronousSends(bool on) { this->Synchronous = on; }

  /// Pieces travel in chunks of about this many bytes (whole rows of all channels, at least one
  /// row): each chunk is composited as soon as it arrives, while the next ones are on their way
  /// and while it is still in cache. 0 sends every transfer as one piece.
  static constexpr std::size_t DefaultChunkBytes = 2 * 1024 * 1024;
  void SetChunkBytes(std::size_t bytes) { this->ChunkBytes = bytes; }
  /// Pieces of one peer received at a time (buffers of one chunk each).
  static constexpr int RingDepth = 3;

  /// Composites `local` (this process's IAF, full image) by `schedule`; returns this process's
  /// part of the result. `local` is consumed (its storage is reused).
  /// Preconditions (collective): every rank of the communicator calls it with the same schedule
  /// and order, images of the same width, bins and channels; `local` is the identity outside
  /// `valid`.
  RafPiece composite(const CompositeSchedule& schedule, const std::vector<int>& order,
    RafImage&& local, const PixelRect& valid);

  const CompositeStats& stats() const { return this->Stats; }

private:
  /// Message storage that is not zero-filled when it grows: a receive buffer is sized for the
  /// worst case, and only the pages a message actually fills are ever touched.
  struct Buffer
  {
    std::unique_ptr<char[]> bytes;
    std::size_t size = 0, capacity = 0;
    char* data() { return this->bytes.get(); }
    const char* data() const { return this->bytes.get(); }
    void resize(std::size_t n)
    {
      if (n > this->capacity)
      {
        this->bytes.reset(new char[n]);
        this->capacity = n;
      }
      this->size = n;
    }
  };
  /// A piece of a transfer travels as 1 + C messages with the same tag (MPI keeps their order): the Header
  /// with `runs` Run records, then one message per channel (F: N floats per pixel of the runs, in
  /// run order; T; D, Tau, M1 and M2 when present). Channels are sent straight from the image when the
  /// runs are whole rows (a dense full-width rectangle: one contiguous block per channel), and
  /// from a packed copy otherwise.
  struct Header
  {
    std::int32_t x0, x1, y0, y1;
    std::int32_t runs;
    std::int32_t cover0, cover1; ///< the rows this piece accounts for (its own, identity around)
    std::int32_t more;           ///< pieces of the same transfer still to come
  };
  struct Run
  {
    std::int32_t y, x, n;
  };
  static constexpr int MaxSegments = 7;
  /// The 1 + C messages of one transfer: where their bytes are and how many.
  struct Segments
  {
    const void* data[MaxSegments] = {};
    std::size_t bytes[MaxSegments] = {};
  };
  /// Byte offsets of the header and of each channel in a buffer for rectangle r (the worst case
  /// of runs and pixels), 64-byte aligned.
  struct Layout
  {
    std::size_t at[MaxSegments] = {};
    std::size_t total = 0;
  };
  /// One piece of a child for this process's new rows: a received transfer (its header and
  /// channels and the bytes each message brought).
  struct Piece
  {
    const char* header;
    const float* channel[MaxSegments - 1];
    std::size_t bytes[MaxSegments];
    int child;
    int arrived;
    int seq; ///< the peer's pieces are numbered in the order sent
  };

  int segments() const
  {
    return 3 + (this->Depth ? 1 : 0) + (this->Tau ? 1 : 0) + (this->Moments ? 2 : 0);
  }
  Layout layout(const PixelRect& r) const;
  /// Pieces keep their rows in storage whose first row is image row `base` (<= rows.begin): a
  /// piece composited in place keeps the storage of the rows it held before.
  /// The runs of `r` into `out`, and the messages to send: channels copied into `out`, or left
  /// where they are in `from` when the runs are whole rows.
  Segments pack(const RafPiece& from, int base, const PixelRect& r, Buffer& out) const;
  /// The new piece of `rows` (base rows.begin), sized; its values are set by placeRows.
  void startFrom(RafPiece& next, const RowSpan& rows, const PixelRect& r);
  /// Rows `span` of the new piece: the process's own rectangle `r` of `from` copied in, the
  /// identity everywhere else (each value written once).
  void placeRows(RafPiece& next, const RafPiece& from, int fromBase, const PixelRect& r,
    const RowSpan& span) const;
  /// A received piece's header, runs and channels, checked against the rows of `into`; false
  /// when it carries no pixels.
  struct Parsed
  {
    Header header;
    PixelRect rect;
    const Run* runs = nullptr;
    const float *F = nullptr, *T = nullptr, *D = nullptr, *Tau = nullptr, *M1 = nullptr,
                *M2 = nullptr;
  };
  bool parse(const RafPiece& into, const Piece& msg, Parsed& m) const;
  /// `into` composited with the message `msg`, which lies behind (or, with inFront, in front of)
  /// everything `into` holds.
  void compositeMessage(RafPiece& into, int base, const Piece& msg, bool inFront) const;
  /// placeRows(next, from, fromBase, r, span) and then compositeMessage(next, ..., msg, inFront)
  /// in one pass over the span (the piece's rows lie in it; `next` starts at its rows.begin).
  void placeComposited(RafPiece& next, const RafPiece& from, int fromBase, const PixelRect& r,
    const RowSpan& span, const Piece& msg, bool inFront) const;
  /// The piece's rows moved to the front of its storage (first row `base`), the rest cut off.
  void compact(RafPiece& piece, int base) const;
  /// Rows per chunk: ChunkBytes of all channels, at least one row (0 bytes: no chunking).
  int chunkRows() const;
  /// The pieces of transfer t: one per chunk of K rows that the valid rectangle meets (data
  /// rectangles) and the rows each accounts for (the identity rows above and below the valid
  /// rectangle go with the first and last piece; a transfer outside it is one empty piece).
  void chunkSends(const Transfer& t, const PixelRect& valid, int K, std::vector<PixelRect>& data,
    std::vector<RowSpan>& cover) const;

  MPI_Comm Comm;
  int Rank = 0;
  bool Synchronous = false;
  int Width = 0, Bins = 0;
  bool Depth = false, Tau = false, Moments = false;
  CompositeStats Stats;
  std::vector<Buffer> SendBuffers, RecvBuffers;
  RafImage Spare; ///< storage of an earlier stage's piece, reused by the next one
  std::vector<MPI_Request> Requests, SendRequests;
  std::size_t ChunkBytes = DefaultChunkBytes;
  mutable std::vector<Run> RunScratch;
};

/// Identity IAF (F = 0, T = 1, D = Tau = 0) of `rows` rows.
RafImage identityImage(int width, int rows, int bins, bool depth, bool tau, bool moments = false);

/// `img` resized to `rows` rows and set to the identity, reusing its storage.
void resetToIdentity(
  RafImage& img, int width, int rows, int bins, bool depth, bool tau, bool moments = false);

/// Rows r of `rect` clipped to `rows`.
PixelRect clipRows(const PixelRect& rect, const RowSpan& rows);
}

#endif
