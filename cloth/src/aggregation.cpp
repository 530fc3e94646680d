#include "largesteps/cloth/aggregation.h"

#include <map>

namespace largesteps::cloth {

namespace {

// An undirected graph without self loops; weight = how many fine pattern entries join two nodes.
struct WeightedGraph {
  Index nodes = 0;
  std::vector<Index> start;
  std::vector<Index> neighbours;
  std::vector<Index> weights;
};

WeightedGraph graphOfPattern(const BlockSparsityPattern& pattern) {
  WeightedGraph graph;
  graph.nodes = pattern.rows;
  graph.start.assign(pattern.rows + 1, 0);
  for (Index i = 0; i < pattern.rows; ++i) {
    for (Index slot = pattern.rowStart[i]; slot < pattern.rowStart[i + 1]; ++slot) {
      if (pattern.columns[slot] == i)
        continue;
      graph.neighbours.push_back(pattern.columns[slot]);
      graph.weights.push_back(1);
    }
    graph.start[i + 1] = static_cast<Index>(graph.neighbours.size());
  }
  return graph;
}

// Greedy matching in node order: each unmatched node joins its unmatched neighbour of largest
// weight (ties to the lower index); a node with no unmatched neighbour stays alone.
std::vector<Index> matchNodes(const WeightedGraph& graph, Index& groupCount) {
  std::vector<Index> group(graph.nodes, -1);
  groupCount = 0;
  for (Index i = 0; i < graph.nodes; ++i) {
    if (group[i] >= 0)
      continue;
    Index best = -1, bestWeight = 0;
    for (Index k = graph.start[i]; k < graph.start[i + 1]; ++k) {
      const Index j = graph.neighbours[k];
      if (group[j] >= 0 || graph.weights[k] <= bestWeight)
        continue;
      best = j;
      bestWeight = graph.weights[k];
    }
    group[i] = groupCount;
    if (best >= 0)
      group[best] = groupCount;
    ++groupCount;
  }
  return group;
}

WeightedGraph contract(const WeightedGraph& graph, const std::vector<Index>& group,
                       Index groupCount) {
  std::vector<std::map<Index, Index>> rows(groupCount);
  for (Index i = 0; i < graph.nodes; ++i) {
    for (Index k = graph.start[i]; k < graph.start[i + 1]; ++k) {
      const Index a = group[i], b = group[graph.neighbours[k]];
      if (a != b)
        rows[a][b] += graph.weights[k];
    }
  }
  WeightedGraph coarse;
  coarse.nodes = groupCount;
  coarse.start.assign(groupCount + 1, 0);
  for (Index a = 0; a < groupCount; ++a) {
    for (const auto& [b, weight] : rows[a]) {
      coarse.neighbours.push_back(b);
      coarse.weights.push_back(weight);
    }
    coarse.start[a + 1] = static_cast<Index>(coarse.neighbours.size());
  }
  return coarse;
}

}  // namespace

Aggregation aggregateByMatching(const BlockSparsityPattern& pattern, int rounds) {
  Aggregation aggregation;
  aggregation.aggregateOf.resize(pattern.rows);
  for (Index i = 0; i < pattern.rows; ++i)
    aggregation.aggregateOf[i] = i;
  aggregation.coarseCount = pattern.rows;
  WeightedGraph graph = graphOfPattern(pattern);
  for (int round = 0; round < rounds; ++round) {
    Index groupCount = 0;
    const std::vector<Index> group = matchNodes(graph, groupCount);
    for (Index& aggregate : aggregation.aggregateOf)
      aggregate = group[aggregate];
    aggregation.coarseCount = groupCount;
    if (round + 1 < rounds)
      graph = contract(graph, group, groupCount);
  }
  aggregation.memberStart.assign(aggregation.coarseCount + 1, 0);
  for (Index aggregate : aggregation.aggregateOf)
    ++aggregation.memberStart[aggregate + 1];
  for (Index a = 0; a < aggregation.coarseCount; ++a) {
    aggregation.memberStart[a + 1] += aggregation.memberStart[a];
  }
  aggregation.members.resize(pattern.rows);
  std::vector<Index> next(aggregation.memberStart.begin(), aggregation.memberStart.end() - 1);
  for (Index i = 0; i < pattern.rows; ++i) {
    aggregation.members[next[aggregation.aggregateOf[i]]++] = i;
  }
  return aggregation;
}

BlockSparsityPattern coarsePattern(const BlockSparsityPattern& fine,
                                   const Aggregation& aggregation) {
  std::vector<std::pair<Index, Index>> pairs;
  for (Index i = 0; i < fine.rows; ++i) {
    for (Index slot = fine.rowStart[i]; slot < fine.rowStart[i + 1]; ++slot) {
      const Index a = aggregation.aggregateOf[i];
      const Index b = aggregation.aggregateOf[fine.columns[slot]];
      if (a < b)
        pairs.emplace_back(a, b);
    }
  }
  return BlockSparsityPattern::fromPairs(aggregation.coarseCount, pairs);
}

}  // namespace largesteps::cloth
