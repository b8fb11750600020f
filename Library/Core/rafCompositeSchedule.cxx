#include "rafCompositeSchedule.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace raf
{
RowSpan intersect(const RowSpan& a, const RowSpan& b)
{
  RowSpan r{ std::max(a.begin, b.begin), std::min(a.end, b.end) };
  if (r.end < r.begin)
  {
    r.end = r.begin;
  }
  return r;
}

RowSpan evenSplit(int height, int n, int m)
{
  const std::int64_t h = height;
  return { static_cast<int>(h * m / n), static_cast<int>(h * (m + 1) / n) };
}

const char* strategyName(CompositeStrategy s)
{
  switch (s)
  {
    case CompositeStrategy::TwoThreeSwap:
      return "2-3 swap";
    case CompositeStrategy::DirectSend:
      return "direct send";
    case CompositeStrategy::Gather:
      return "gather";
  }
  return "unknown";
}

int CompositeSchedule::Group::childOf(int position) const
{
  // bounds is sorted; child i holds [bounds[i], bounds[i+1]).
  const auto it = std::upper_bound(this->bounds.begin(), this->bounds.end(), position);
  return static_cast<int>(it - this->bounds.begin()) - 1;
}

CompositeSchedule::CompositeSchedule(
  CompositeStrategy strategy, int processes, int height, int gatherRoot)
  : Strategy(strategy)
  , P(processes)
  , Height(height)
{
  if (processes < 1)
  {
    throw std::invalid_argument("compositing needs at least one process");
  }
  if (height < 0)
  {
    throw std::invalid_argument("compositing needs an image height >= 0");
  }
  if (gatherRoot < 0 || gatherRoot >= processes)
  {
    std::ostringstream msg;
    msg << "gather root " << gatherRoot << " is not a position of " << processes << " processes";
    throw std::invalid_argument(msg.str());
  }
  if (processes == 1)
  {
    return; // nothing to exchange
  }
  switch (strategy)
  {
    case CompositeStrategy::TwoThreeSwap:
    {
      // Level by level: the current children (runs of positions) grouped 2 by 2, the last group
      // taking 3 when their number is odd.
      std::vector<int> runs(static_cast<std::size_t>(processes) + 1);
      for (int q = 0; q <= processes; ++q)
      {
        runs[static_cast<std::size_t>(q)] = q;
      }
      while (runs.size() > 2)
      {
        const int children = static_cast<int>(runs.size()) - 1;
        std::vector<Group> stage;
        std::vector<int> next{ 0 };
        int c = 0;
        while (c < children)
        {
          const int take = (children - c == 3) ? 3 : 2;
          Group g;
          g.bounds.assign(runs.begin() + c, runs.begin() + c + take + 1);
          stage.push_back(std::move(g));
          next.push_back(runs[static_cast<std::size_t>(c + take)]);
          c += take;
        }
        this->Stages.push_back(std::move(stage));
        runs = std::move(next);
      }
      break;
    }
    case CompositeStrategy::DirectSend:
    case CompositeStrategy::Gather:
    {
      Group g;
      for (int q = 0; q <= processes; ++q)
      {
        g.bounds.push_back(q);
      }
      if (strategy == CompositeStrategy::Gather)
      {
        g.root = gatherRoot;
      }
      this->Stages.push_back({ std::move(g) });
      break;
    }
  }
  for (const auto& stage : this->Stages)
  {
    std::vector<int> index(static_cast<std::size_t>(processes), -1);
    for (std::size_t gi = 0; gi < stage.size(); ++gi)
    {
      for (int q = stage[gi].first(); q < stage[gi].last(); ++q)
      {
        index[static_cast<std::size_t>(q)] = static_cast<int>(gi);
      }
    }
    this->GroupIndex.push_back(std::move(index));
  }
  // Slots: the order in which a group's members take the even split of the image. Members are
  // sorted by the middle of the rows they hold entering the stage (ties: front first), so each
  // new span lies inside, or mostly inside, the rows its member already holds: for a power of
  // two every member keeps half of its rows and sends the other half (binary swap's volume,
  // 1/2 + 1/4 + ... of the image), instead of handing rows to the member next in visibility
  // order. Any order composites correctly (the receives name the children); this one moves
  // the fewest rows and lets every member composite in place.
  const std::size_t Pz = static_cast<std::size_t>(processes);
  this->Slot.assign(this->Stages.size(), std::vector<int>(Pz, 0));
  this->Member.assign(this->Stages.size(), std::vector<int>(Pz, 0));
  std::vector<int> at;
  for (int st = 0; st < this->stages(); ++st)
  {
    std::vector<int>& slot = this->Slot[static_cast<std::size_t>(st)];
    std::vector<int>& member = this->Member[static_cast<std::size_t>(st)];
    for (const Group& g : this->Stages[static_cast<std::size_t>(st)])
    {
      if (st == 0)
      {
        for (int q = g.first(); q < g.last(); ++q)
        {
          slot[static_cast<std::size_t>(q)] = q - g.first();
          member[static_cast<std::size_t>(q)] = q;
        }
        continue;
      }
      // Each child (a group of the stage before) holds its rows split in slot order, so its
      // members are already sorted by the middle of their rows: merge the children's lists.
      const int children = static_cast<int>(g.bounds.size()) - 1;
      at.assign(static_cast<std::size_t>(children), 0);
      for (int k = 0; k < g.members(); ++k)
      {
        int best = -1;
        std::int64_t bestMiddle = 0;
        for (int c = 0; c < children; ++c)
        {
          const int first = g.bounds[static_cast<std::size_t>(c)];
          const int n = g.bounds[static_cast<std::size_t>(c) + 1] - first;
          const int m = at[static_cast<std::size_t>(c)];
          if (m >= n)
          {
            continue;
          }
          const RowSpan r = evenSplit(height, n, m);
          const std::int64_t middle = static_cast<std::int64_t>(r.begin) + r.end;
          if (best < 0 || middle < bestMiddle)
          {
            best = c;
            bestMiddle = middle;
          }
        }
        const Group& child = this->Stages[static_cast<std::size_t>(st) - 1][static_cast<std::size_t>(
          this->GroupIndex[static_cast<std::size_t>(st) - 1][static_cast<std::size_t>(
            g.bounds[static_cast<std::size_t>(best)])])];
        const int q = this->memberAt(st - 1, child, at[static_cast<std::size_t>(best)]++);
        slot[static_cast<std::size_t>(q)] = k;
        member[static_cast<std::size_t>(g.first() + k)] = q;
      }
    }
  }
}

const CompositeSchedule::Group& CompositeSchedule::groupOf(int stage, int position) const
{
  const auto s = static_cast<std::size_t>(stage);
  return this->Stages[s][static_cast<std::size_t>(this->GroupIndex[s][static_cast<std::size_t>(position)])];
}

RowSpan CompositeSchedule::spanAfter(int stage, int position) const
{
  const Group& g = this->groupOf(stage, position);
  if (g.root >= 0)
  {
    return position == g.root ? RowSpan{ 0, this->Height } : RowSpan{ 0, 0 };
  }
  return evenSplit(this->Height, g.members(), this->slotOf(stage, position));
}

int CompositeSchedule::slotOf(int stage, int position) const
{
  return this->Slot[static_cast<std::size_t>(stage)][static_cast<std::size_t>(position)];
}

int CompositeSchedule::memberAt(int stage, const Group& g, int slot) const
{
  return this->Member[static_cast<std::size_t>(stage)][static_cast<std::size_t>(g.first() + slot)];
}

RowSpan CompositeSchedule::spanBefore(int stage, int position) const
{
  return stage == 0 ? RowSpan{ 0, this->Height } : this->spanAfter(stage - 1, position);
}

namespace
{
/// Members [m0, m1) of an even split of `height` rows among n whose spans may meet `rows`
/// (a few of them may be empty when there are more members than rows). Member m holds
/// [floor(h m / n), floor(h (m + 1) / n)): the first member ending after rows.begin is
/// ceil(n (begin + 1) / h) - 1, the first beginning at or after rows.end is ceil(n end / h).
void membersMeeting(int height, int n, const RowSpan& rows, int& m0, int& m1)
{
  if (rows.empty() || n <= 0 || height <= 0)
  {
    m0 = m1 = 0;
    return;
  }
  const std::int64_t h = height, N = n;
  m0 = static_cast<int>((N * (rows.begin + 1) + h - 1) / h - 1);
  m1 = static_cast<int>(std::min<std::int64_t>(N, (N * rows.end + h - 1) / h));
  m0 = std::max(0, std::min(m0, n));
  m1 = std::max(m0, m1);
}
}

StagePlan CompositeSchedule::plan(int stage, int position) const
{
  StagePlan p;
  this->plan(stage, position, p);
  return p;
}

void CompositeSchedule::plan(int stage, int position, StagePlan& plan) const
{
  if (stage < 0 || stage >= this->stages() || position < 0 || position >= this->P)
  {
    throw std::out_of_range("no such stage or position in the compositing schedule");
  }
  const Group& g = this->groupOf(stage, position);
  plan.sends.clear();
  plan.receives.clear();
  plan.before = this->spanBefore(stage, position);
  plan.after = this->spanAfter(stage, position);
  plan.children = static_cast<int>(g.bounds.size()) - 1;
  const int myChild = g.childOf(position);
  if (g.root >= 0)
  {
    // Gather: everyone's rows go to the root, which receives all of them in order.
    if (position != g.root && !plan.before.empty())
    {
      plan.sends.push_back({ g.root, plan.before, myChild });
    }
    if (position == g.root)
    {
      for (int r = g.first(); r < g.last(); ++r)
      {
        const RowSpan in = intersect(this->spanBefore(stage, r), plan.after);
        if (!in.empty())
        {
          plan.receives.push_back({ r, in, g.childOf(r) });
        }
      }
    }
    return;
  }
  // Sends: the group's members whose new span meets the rows held now.
  int m0, m1;
  membersMeeting(this->Height, g.members(), plan.before, m0, m1);
  for (int m = m0; m < m1; ++m)
  {
    const int r = this->memberAt(stage, g, m);
    const RowSpan out = intersect(plan.before, evenSplit(this->Height, g.members(), m));
    if (r != position && !out.empty())
    {
      plan.sends.push_back({ r, out, myChild });
    }
  }
  // Receives: in every child, the members whose current rows meet the new span. Entering the
  // first stage every position holds all rows (a child of one position).
  for (int c = 0; c + 1 < static_cast<int>(g.bounds.size()); ++c)
  {
    const int first = g.bounds[static_cast<std::size_t>(c)];
    const int n = g.bounds[static_cast<std::size_t>(c) + 1] - first;
    int c0 = 0, c1 = 1;
    if (stage > 0)
    {
      membersMeeting(this->Height, n, plan.after, c0, c1);
    }
    for (int m = c0; m < c1; ++m)
    {
      // the child is a group of the stage before: its member in slot m holds split m of it
      const int r = stage > 0 ? this->memberAt(stage - 1, this->groupOf(stage - 1, first), m) : first + m;
      const RowSpan in = intersect(this->spanBefore(stage, r), plan.after);
      if (!in.empty())
      {
        plan.receives.push_back({ r, in, c });
      }
    }
  }
}

RowSpan CompositeSchedule::finalSpan(int position) const
{
  if (position < 0 || position >= this->P)
  {
    throw std::out_of_range("no such position in the compositing schedule");
  }
  return this->stages() == 0 ? RowSpan{ 0, this->Height }
                             : this->spanAfter(this->stages() - 1, position);
}

std::uint64_t CompositeSchedule::messageCount() const
{
  std::uint64_t n = 0;
  StagePlan p;
  for (int s = 0; s < this->stages(); ++s)
  {
    for (int q = 0; q < this->P; ++q)
    {
      this->plan(s, q, p);
      n += p.sends.size();
    }
  }
  return n;
}
}
