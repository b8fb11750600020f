// Who sends which rows of the image to whom, stage by stage, to composite interval attenuation
// functions held by p processes in visibility order. Pure bookkeeping, no communication: the MPI
// executor (Library/Parallel) moves the data, and unit tests check the schedule for any p.
//
// Processes are named by their *position* in front-to-back order (0 = nearest the camera).
// Every process starts holding its full-image IAF. A stage partitions the positions into groups
// of consecutive children; a child is a run of consecutive positions that together hold one
// composited image, split by rows among them. Inside a group the image is split anew into one
// row span per member, handed out in the order of the rows the members hold (so that each keeps
// rows it has: binary swap's volume for a power of two); each member sends every other member
// the rows of its span that fall in theirs, and composites what it receives in child order (front child first). The operator is
// associative, so any grouping of consecutive children gives the serial result.
//
//  - TwoThreeSwap (Yu, Wang, Ma, SC08): each stage groups the current children 2 by 2 (the last
//    group takes 3 when their number is odd), so any p works, every process is busy in every
//    stage, there are ceil(log2 p) stages at most, and each process exchanges with at most
//    about four peers per stage: at most 4 p log2 p messages in all.
//  - DirectSend: one stage, one group of p single-position children: p (p - 1) messages.
//  - Gather (the naive baseline): one stage in which everyone sends the full image to one root.
#ifndef rafCompositeSchedule_h
#define rafCompositeSchedule_h

#include <cstdint>
#include <vector>

namespace raf
{
/// Rows [begin, end) of the image, top row 0.
struct RowSpan
{
  int begin = 0;
  int end = 0;
  int size() const { return end > begin ? end - begin : 0; }
  bool empty() const { return end <= begin; }
  bool operator==(const RowSpan& o) const { return begin == o.begin && end == o.end; }
};

RowSpan intersect(const RowSpan& a, const RowSpan& b);

/// Member m of n splits `height` rows evenly (the first spans are never larger than the last).
RowSpan evenSplit(int height, int n, int m);

enum class CompositeStrategy
{
  TwoThreeSwap = 0,
  DirectSend = 1,
  Gather = 2
};

const char* strategyName(CompositeStrategy s);

/// One transfer of rows between this position and `peer` (a position); `child` is the order slot
/// (0 = front) of the received rows in the receiver's group.
struct Transfer
{
  int peer = 0;
  RowSpan rows;
  int child = 0;
};

/// What one position does in one stage. Receives include the position itself (a local copy of
/// its own rows) so that the executor composites every child the same way.
struct StagePlan
{
  RowSpan before;               ///< rows held entering the stage
  RowSpan after;                ///< rows held leaving it
  int children = 0;             ///< children in this position's group
  std::vector<Transfer> sends;  ///< to other positions
  std::vector<Transfer> receives; ///< from every position whose rows meet `after`, self included
};

class CompositeSchedule
{
public:
  /// Throws std::invalid_argument for p < 1 or height < 0.
  CompositeSchedule(CompositeStrategy strategy, int processes, int height, int gatherRoot = 0);

  CompositeStrategy strategy() const { return this->Strategy; }
  int processes() const { return this->P; }
  int height() const { return this->Height; }
  int stages() const { return static_cast<int>(this->Stages.size()); }

  /// The plan of `position` in `stage` (0-based).
  StagePlan plan(int stage, int position) const;
  /// The same into `out`, reusing its storage (for loops over many positions).
  void plan(int stage, int position, StagePlan& out) const;
  /// The rows `position` holds at the end: its part of the final image (possibly empty).
  RowSpan finalSpan(int position) const;
  /// Messages between distinct positions over all stages (local copies not counted).
  std::uint64_t messageCount() const;

  /// A group of one stage: `children[i]` = [first, last) positions of child i, front to back.
  struct Group
  {
    std::vector<int> bounds; ///< child i covers positions [bounds[i], bounds[i + 1])
    int root = -1;           ///< Gather: the one member that receives everything
    int first() const { return bounds.front(); }
    int last() const { return bounds.back(); }
    int members() const { return bounds.back() - bounds.front(); }
    int childOf(int position) const;
  };
  const std::vector<Group>& groups(int stage) const { return this->Stages.at(static_cast<std::size_t>(stage)); }

private:
  RowSpan spanAfter(int stage, int position) const;
  RowSpan spanBefore(int stage, int position) const;
  const Group& groupOf(int stage, int position) const;
  /// The split of its group's rows that `position` takes in `stage` (0 = the top rows).
  int slotOf(int stage, int position) const;
  /// The member of group g (of `stage`) that takes split `slot`.
  int memberAt(int stage, const Group& g, int slot) const;

  CompositeStrategy Strategy;
  int P, Height;
  std::vector<std::vector<Group>> Stages;
  /// GroupIndex[s][q] = index in Stages[s] of the group holding position q.
  std::vector<std::vector<int>> GroupIndex;
  /// Slot[s][q] = the split position q takes in stage s; Member[s][g.first() + k] = the
  /// position of group g taking split k.
  std::vector<std::vector<int>> Slot, Member;
};
}

#endif
