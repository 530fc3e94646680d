#include "largesteps/engine/frame_output.h"

#include <cstdio>
#include <stdexcept>

namespace largesteps::engine {

StatsWriter::StatsWriter(const std::filesystem::path& path) : path_(path), file_(path) {
  if (!file_) throw std::runtime_error("cannot write " + path.string());
  file_ << "frame,time,steps,rejected,steps_at_floor,failed,cg_iterations,cg_residual_max,"
           "smallest_step,max_strain,over_budget,ms_step,ms_wall,ms_forces,ms_assembly,ms_solve,"
           "ms_integrate,ms_collide,contacts,self_contacts,edge_contacts,crossing_rejections,"
           "penetrations,ms_render,ms_limit,strain_before_limit,budget_ms,budget_ms_used,"
           "solve_error_max,subdivisions_refused,forced_retries,contact_solves_refused,iteration_cap\n";
}

void StatsWriter::write(const FrameRecord& record, double msRender) {
  if (record.components.empty()) return;
  const ComponentFrame& first = record.components.front();
  const cloth::FrameProfile& p = first.profile;
  char line[768];
  std::snprintf(line, sizeof line,
                "%d,%.6f,%d,%d,%d,%d,%d,%.3e,%.6e,%.6e,%d,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%d,%d,%d,"
                "%d,%d,%.3f,%.3f,%.6e,%.3f,%.3f,%.3e,%d,%d,%d,%d\n",
                record.frame, record.time, p.steps, p.rejected, p.stepsAtFloor, p.failed ? 1 : 0,
                p.cgIterations, p.cgResidualMax, p.smallestStep, p.maxStrain,
                first.overBudget ? 1 : 0, p.cpuMsTotal, p.msTotal, p.msForces, p.msAssembly, p.msSolve,
                p.msIntegrate, p.msCollide, p.contacts, p.selfContacts, p.edgeContacts,
                p.crossingRejections, p.penetrations, msRender, p.msLimit, p.strainBeforeLimitMax,
                p.budgetMs, p.budgetMsUsed, p.solveErrorMax, p.subdivisionsRefused,
                p.forcedRetries, p.contactSolvesRefused, p.iterationCap);
  file_ << line;
  file_.flush();  // a run stopped part-way still leaves every finished frame on disk
  if (!file_) throw std::runtime_error("cannot write " + path_.string());
}

void writeObj(const std::filesystem::path& path, const FrameLoop& loop) {
  std::FILE* file = std::fopen(path.string().c_str(), "w");
  if (file == nullptr) throw std::runtime_error("cannot write " + path.string());
  // One object per cloth; OBJ indices count from 1 over the whole file, so each cloth's
  // vertices and texture coordinates are offset by those written before it.
  std::size_t vertexOffset = 0, uvOffset = 0;
  for (const auto& component : loop.components()) {
    const cloth::Cloth& cloth = component->cloth();
    std::fprintf(file, "o %s\n", component->name().c_str());
    const cloth::Vector& x = cloth.state().positions;
    for (cloth::Index i = 0; i < cloth.asset().particleCount(); ++i) {
      std::fprintf(file, "v %.9g %.9g %.9g\n", x[3 * i], x[3 * i + 1], x[3 * i + 2]);
    }
    const auto& triangles = cloth.asset().triangles();
    const auto& rest = cloth.asset().restCoordinates();
    for (std::size_t t = 0; t < triangles.size(); ++t) {
      for (int c = 0; c < 3; ++c)
        std::fprintf(file, "vt %.9g %.9g\n", rest[t][c].x(), rest[t][c].y());
    }
    for (std::size_t t = 0; t < triangles.size(); ++t) {
      const auto& p = triangles[t].particles;
      const std::size_t uv = uvOffset + 3 * t + 1;
      std::fprintf(file, "f %zu/%zu %zu/%zu %zu/%zu\n", vertexOffset + p[0] + 1, uv,
                   vertexOffset + p[1] + 1, uv + 1, vertexOffset + p[2] + 1, uv + 2);
    }
    vertexOffset += static_cast<std::size_t>(cloth.asset().particleCount());
    uvOffset += 3 * triangles.size();
  }
  const bool written = std::ferror(file) == 0;
  if (std::fclose(file) != 0 || !written) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace largesteps::engine
