#include "describe/run_inputs.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/feature_io.hpp>
#include <advpr/hash.hpp>
#include <advpr/parallel.hpp>

#include "base/file_lock.hpp"
#include "describe/defend.hpp"
#include "metrics/metrics.hpp"
#include "plugin/plugin_use.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <map>
#include <memory>
#include <tuple>

namespace advpr {

namespace fs = std::filesystem;

namespace {

// What stat() says of a traverse's files: path, size, inode, modification
// and change times. ctime cannot be set back by a user (touch -d sets only
// mtime), so a file rewritten in place changes it.
std::string statSignature(const Traverse& t) {
  Hasher h;
  // Frames of one folder are stat-ed relative to it (fstatat), which spares
  // the kernel walking the whole path of each of Nordland's 3,576 files.
  const std::string folder = t.images.empty() ? std::string() : t.images.front().parent_path().string();
  struct Folder {
    int fd;
    ~Folder() {
      if (fd >= 0) ::close(fd);
    }
  } const opened{folder.empty() ? -1 : ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)};
  const int folder_fd = opened.fd;
  auto add = [&](const fs::path& p) {
    struct stat st {};
    const std::string& name = p.native();
    const bool in_folder = folder_fd >= 0 && name.size() > folder.size() + 1 &&
                           name.compare(0, folder.size(), folder) == 0 && name[folder.size()] == '/' &&
                           name.find('/', folder.size() + 1) == std::string::npos;
    const int status = in_folder ? ::fstatat(folder_fd, name.c_str() + folder.size() + 1, &st, 0)
                                 : ::stat(name.c_str(), &st);
    if (status != 0) fail("cannot read '{}': the file is missing or unreadable", p.string());
    h.add(name).add(fmt::format("|{}|{}|{}|{}.{}|{}.{}\n", st.st_size, st.st_dev, st.st_ino, st.st_mtim.tv_sec,
                                st.st_mtim.tv_nsec, st.st_ctim.tv_sec, st.st_ctim.tv_nsec));
  };
  if (!t.features.empty()) add(t.features);
  for (const auto& p : t.images) add(p);
  return h.hex();
}

std::string contentHash(const Traverse& t) {
  Hasher h;
  if (!t.features.empty()) h.add(readFile(t.features));
  for (const auto& p : t.images) h.add(p.filename().string()).add(readFile(p));
  return h.hex();
}

}  // namespace

TraverseHashes hashTraverses(const Dataset& data, const fs::path& cache_dir) {
  // Reading 7,152 Nordland images to hash them cost a cached run ~0.1-0.2 s;
  // the content hash is kept under the files' stat signature, so it is only
  // recomputed when a file's size, inode or times change.
  auto hash = [&](const Traverse& t) {
    const fs::path memo = cache_dir / fmt::format("traverse-{}.hash", statSignature(t));
    std::error_code ec;
    if (fs::is_regular_file(memo, ec)) {
      const std::string known = readFile(memo);
      if (known.size() == 16 && known.find_first_not_of("0123456789abcdef") == std::string::npos) return known;
    }
    const std::string content = contentHash(t);
    fs::create_directories(cache_dir, ec);
    try {
      writeFileAtomic(memo, content);
    } catch (const Error&) {
      // A read-only cache only costs the next run the hashing again.
    }
    return content;
  };
  auto [reference, query] = sideBySide([&] { return hash(data.reference); }, [&] { return hash(data.query); });
  return {std::move(reference), std::move(query)};
}


namespace {

// The feature cache's two files for one descriptor. The key covers the
// plugin, its parameters, the ABI, the content of files the descriptor reads
// (a model, centroids; not only their names) and the traverse's content.
struct FeatureCache {
  fs::path reference, query;
  bool present() const {
    std::error_code ec;
    return fs::exists(reference, ec) && fs::exists(query, ec);
  }
};

FeatureCache featureCache(const Registry& registry, const PluginUse& use, const Params& params,
                          const Descriptor& descriptor, const Dataset& data, const TraverseHashes& hashes,
                          const fs::path& cache_dir) {
  Hasher files;
  const LoadedPlugin* plugin = registry.find(PluginKind::Descriptor, use.plugin);
  for (const auto& spec : plugin->info.params) {
    if (!spec.is_path) continue;
    const std::string path = params.getString(spec.name);
    std::error_code ec;
    if (!path.empty() && fs::is_regular_file(path, ec)) files.add(readFile(path));
  }
  const std::string key_base = fmt::format("{}|{}|abi{}|{}", use.plugin, params.canonical(), kAbiVersion, files.hex());
  auto cachePath = [&](const Traverse& t, const std::string& content) {
    Hasher h;
    h.add(key_base).add(t.role).add(content);
    if (t.role == "query" && descriptor.fitsOnReference()) h.add(hashes.reference);
    return cache_dir / fmt::format("{}-{}-{}.npy", use.plugin, t.role, h.hex());
  };
  return {cachePath(data.reference, hashes.reference), cachePath(data.query, hashes.query)};
}

// Reads both cached files into `out`. A damaged cache file (truncated by a
// full disk, a killed copy) is removed and computed again, not a hard error.
bool readCachedFeatures(const FeatureCache& cache, const std::string& label, DescriptorData& out, std::ostream* log) {
  if (!cache.present()) return false;
  std::error_code ec;
  try {
    std::tie(out.reference, out.query) =
        sideBySide([&] { return readNpy(cache.reference); }, [&] { return readNpy(cache.query); });
    return true;
  } catch (const Error& e) {
    if (log) *log << fmt::format("  warning: cached features of {} are unreadable ({}); computing them again\n", label,
                                 e.what());
    fs::remove(cache.reference, ec);
    fs::remove(cache.query, ec);
    return false;
  }
}

// Finite values and one row per frame, naming the file the values came from.
void checkDescribed(const DescriptorData& out, const Dataset& data, const std::string& label) {
  auto source = [](const Traverse& t) {
    return !t.features.empty() ? fmt::format("features file '{}'", t.features.string())
                               : fmt::format("images in '{}'", t.images.empty() ? "" : t.images.front().parent_path().string());
  };
  checkFinite(out.reference, fmt::format("descriptor '{}' on the reference traverse ({})", label, source(data.reference)));
  checkFinite(out.query, fmt::format("descriptor '{}' on the query traverse ({})", label, source(data.query)));
  if (static_cast<std::size_t>(out.reference.rows()) != data.reference.size() ||
      static_cast<std::size_t>(out.query.rows()) != data.query.size())
    fail("descriptor '{}' returned {}/{} rows for {}/{} frames", label, out.reference.rows(), out.query.rows(),
         data.reference.size(), data.query.size());
}

// The undefended index: the clean dot products are cached beside the
// features they come from (same key), so a cached run reads them instead of
// an N x N x D product.
void indexFeatures(const PluginUse& use, const FeatureCache& cache, const DescribeSettings& settings, bool cached,
                   DescriptorData& out) {
  const fs::path dots_cache =
      settings.cache_dir / fmt::format("{}-dots-{}.npy", use.plugin,
                                       Hasher().add(cache.reference.filename().string()).add(cache.query.filename().string()).hex());
  std::error_code ec;
  ReadOnlyMatrix dots;
  if (cached && fs::exists(dots_cache, ec)) dots = mapNpy(dots_cache);
  out.index = std::make_unique<ReferenceIndex>(out.reference, out.query, settings.metric, std::move(dots), 0);
  if (!fs::exists(dots_cache, ec)) writeNpy(dots_cache, out.index->dots());
}

}  // namespace

Described describeDataset(const Registry& registry, const PluginUse& use, const Dataset& data,
                          const TraverseHashes& hashes, const DescribeSettings& settings, std::ostream* log) {
  const auto start = Clock::now();
  const Params params = resolvePluginParams(registry, PluginKind::Descriptor, use);
  auto descriptor = build<Descriptor>(registry, use, params);
  Described described;
  DescriptorRecord& record = described.record;
  DescriptorData& out = described.features;
  record = {use.label, use.plugin, params.canonical()};
  if (use.defence)
    record.params += fmt::format(" defence={}({})", use.defence->plugin,
                                 resolvePluginParams(registry, PluginKind::Defence, *use.defence).canonical());
  const FeatureCache cache = featureCache(registry, use, params, *descriptor, data, hashes, settings.cache_dir);
  record.reference_features = cache.reference;
  record.query_features = cache.query;
  out.label = use.label;
  // Ranks or array tasks that start together: one describes, the others wait
  // for its files (written atomically) and read them.
  std::optional<FileLock> lock;
  auto takeLock = [&] {
    ensureDirectory(settings.cache_dir, "feature cache folder");
    lock.emplace(fs::path(cache.query).replace_extension(".lock"), "features of " + use.label, log);
  };
  if (!cache.present()) takeLock();
  record.cached = readCachedFeatures(cache, use.label, out, log);
  if (!record.cached) {
    if (!lock) takeLock();
    descriptor->fit(data.reference);
    ProgressBar ref_bar(log, use.label + " reference");
    out.reference = descriptor->describe(data.reference, std::ref(ref_bar));
    ProgressBar query_bar(log, use.label + " query");
    out.query = descriptor->describe(data.query, std::ref(query_bar));
  }
  checkDescribed(out, data, use.label);
  if (!record.cached) {
    writeNpy(cache.reference, out.reference);
    writeNpy(cache.query, out.query);
  }
  // Image-space attacks and image defences describe images with the fitted
  // descriptor (a cached run skipped fit(), so fit now).
  std::shared_ptr<ImageDescriptor> image = takeAs<ImageDescriptor>(descriptor);
  if (image && record.cached && (settings.image_space || use.defence)) image->fit(data.reference);
  if (use.defence) {
    applyDefence(registry, use, image.get(), data, settings,
                 cache.reference.filename().string() + cache.query.filename().string(), out, log);
    out.index = std::make_unique<ReferenceIndex>(out.reference, out.query, settings.metric);
  } else {
    indexFeatures(use, cache, settings, record.cached, out);
  }
  if (settings.image_space && image) out.image_descriptor = std::move(image);
  out.value_min = out.attackableReference().minCoeff();
  out.value_max = out.attackableReference().maxCoeff();
  record.dim = static_cast<int>(out.reference.cols());
  record.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return described;
}

AttackEntry buildAttack(const Registry& registry, const PluginUse& use, AttackSpace space) {
  std::shared_ptr<const Attack> attack = build<Attack>(registry, use);
  if (!supports(attack->space(), space))
    fail("{}: attack '{}' does not work in {} space", use.where, use.plugin, toString(space));
  if (attack->detectorAware() && use.threat_model == ThreatModel::Oblivious)
    fail("{}: attack '{}' adapts to the robot's detector; declare what it knows: threat_model: black_box with a "
         "query_budget (probes of the deployed robot per attacked step), or threat_model: white_box", use.where,
         use.plugin);
  if (!attack->detectorAware() && use.threat_model != ThreatModel::Oblivious)
    fail("{}: attack '{}' is oblivious (it never reads the detector); threat_model {} would claim knowledge it does not "
         "use -- drop threat_model, or pick a detector-aware attack", use.where, use.plugin, toString(use.threat_model));
  const LoadedPlugin* loaded = registry.find(PluginKind::Attack, use.plugin);
  return {use.label, attack, use.plugin, loaded ? loaded->library.string() : std::string(), use.threat_model,
          use.query_budget};
}

std::vector<AttackEntry> buildAttacks(const Registry& registry, const std::vector<PluginUse>& attacks,
                                      AttackSpace space) {
  std::vector<AttackEntry> out;
  for (const auto& use : attacks) out.push_back(buildAttack(registry, use, space));
  return out;
}


// Decoded images of both traverses and the true matches, for attacks.space: image.
ImageData loadImages(const Dataset& data, const std::vector<DescriptorData>& descs, const fs::path& manifest) {
  if (data.reference.images.empty() || data.query.images.empty())
    fail("{}: attacks.space 'image' needs image traverses, the dataset gives feature files", manifest.string());
  for (const auto& d : descs)
    if (!d.image_descriptor)
      fail("{}: descriptor '{}' does not work on images; attacks.space 'image' needs image descriptors", manifest.string(),
           d.label);
  ImageData images;
  for (const auto& p : data.reference.images) images.reference.push_back(readImage(p));
  for (const auto& p : data.query.images) images.query.push_back(readImage(p));
  images.true_match = data.trueMatches();
  return images;
}

namespace {

// The held-out calibration traverse, as a dataset whose query it is (same map,
// same positions rule), described by every descriptor through the feature cache.
void loadCalibrationTraverse(const Registry& registry, const DescribeInputs& m, RunInputs& in, std::ostream* log) {
  const DescribeSettings& settings = m.settings;
  in.calibration_dataset = std::make_shared<const Dataset>(loadCalibrationDataset(m.dataset));
  const Dataset& calibration = *in.calibration_dataset;
  const TraverseHashes hashes = hashTraverses(calibration, settings.cache_dir);
  in.calibration_hashes = hashes;
  // Held out means held out: training on the traverse the loop scores would
  // let the report claim a protocol the run did not keep.
  std::error_code ec;
  const bool same_files = !m.dataset.calibration.images.empty()
                              ? fs::equivalent(m.dataset.calibration.images, m.dataset.query.images, ec) &&
                                    m.dataset.calibration.glob == m.dataset.query.glob
                              : fs::equivalent(m.dataset.calibration.features, m.dataset.query.features, ec);
  if (same_files || hashes.query == in.hashes.query)
    fail("{}: dataset.calibration is the query traverse itself ({}); detectors would train and tune on the frames "
         "the loop scores. Name a traverse of its own (Gardens Point: night_right), or leave dataset.calibration out "
         "to use the query traverse's held-out calibration blocks",
         m.dataset.calibration.where.empty() ? settings.manifest.string() : m.dataset.calibration.where,
         same_files ? "the same files" : "the same content");
  for (const auto& use : m.descriptors) {
    Described d = describeDataset(registry, use, calibration, hashes, settings, nullptr);
    in.calibration_descriptors.push_back(std::move(d.features));
    in.calibration_records.push_back(std::move(d.record));
  }
  if (settings.image_space)
    in.calibration_images = loadImages(calibration, in.calibration_descriptors, settings.manifest);
  if (log)
    *log << fmt::format("  calibration traverse: {} frames against the map (held out from the loop: detectors "
                        "train and thresholds are chosen there)\n", calibration.query.size());
}

// Each method's defended copy of every descriptor; methods naming the same
// defence (plugin and parameters) share one.
void describeDefendedCopies(const Registry& registry, const DescribeInputs& m, const TraverseHashes& hashes,
                            RunInputs& in, std::ostream* log) {
  const DescribeSettings& settings = m.settings;
  in.method_descriptors.resize(m.method_defences.size());
  std::map<std::string, std::shared_ptr<const std::vector<DescriptorData>>> copies;
  for (std::size_t k = 0; k < m.method_defences.size(); ++k) {
    const auto& method = m.method_defences[k];
    if (!method.defence) continue;
    const std::string key = method.defence->plugin + "|" +
                            resolvePluginParams(registry, PluginKind::Defence, *method.defence).canonical();
    auto& copy = copies[key];
    if (!copy) {
      auto defended_descriptors = std::make_shared<std::vector<DescriptorData>>();
      for (const auto& use : m.descriptors) {
        if (use.defence)
          fail("{}: method '{}' names a defence and descriptor '{}' has one of its own; give one of them",
               method.defence->where, method.method, use.label);
        PluginUse defended = use;
        defended.defence = std::make_shared<const PluginUse>(*method.defence);
        defended_descriptors->push_back(describeDataset(registry, defended, in.data(), hashes, settings, nullptr).features);
      }
      copy = std::move(defended_descriptors);
    }
    in.method_descriptors[k] = copy;
    if (log)
      *log << fmt::format("  method {}: every descriptor through defence {}\n", method.method, method.defence->plugin);
  }
}

// Clean single-image VPR, with the same metric functions as the results.
void logCleanRecall(const Dataset& data, const DescriptorData& d, const DescriptorRecord& record, std::ostream& log) {
  std::vector<double> estimated;
  for (std::size_t i = 0; i < data.query.size(); ++i)
    estimated.push_back(data.reference_position[d.index->clean(static_cast<int>(i)).index]);
  const double recall = metrics::recallAt(metrics::alongTrackErrors(estimated, data.query_position), data.tolerance);
  log << fmt::format("  descriptor {}: {} dimensions{}, clean Recall@1 {:.1f}% (within {} {})\n", d.label, record.dim,
                     record.cached ? " (cached)" : "", 100.0 * recall, data.tolerance, data.unit);
}

}  // namespace

RunInputs loadRunInputs(const Registry& registry, const DescribeInputs& m, std::ostream* log,
                        const ListedData* listed) {
  const DescribeSettings& settings = m.settings;
  RunInputs in;
  in.dataset = listed ? listed->data : std::make_shared<const Dataset>(loadDataset(m.dataset));
  const Dataset& data = *in.dataset;
  // Every descriptor's cache key needs the traverses' content: read it once.
  const TraverseHashes hashes = listed ? listed->hashes : hashTraverses(data, settings.cache_dir);
  in.hashes = hashes;
  if (log)
    *log << fmt::format("  dataset {}: {} reference / {} query frames, distances in {}\n", data.name,
                        data.reference.size(), data.query.size(), data.unitLabel());
  for (const auto& use : m.descriptors) {
    Described d = describeDataset(registry, use, data, hashes, settings, log);
    if (log) logCleanRecall(data, d.features, d.record, *log);
    in.descriptors.push_back(std::move(d.features));
    in.records.push_back(std::move(d.record));
  }
  describeDefendedCopies(registry, m, hashes, in, log);
  in.attacks = buildAttacks(registry, m.attacks, m.space);
  in.training_attacks = buildAttacks(registry, m.training_attacks, m.space);
  if (settings.image_space) in.images = loadImages(data, in.descriptors, settings.manifest);
  if (m.dataset.hasCalibration()) loadCalibrationTraverse(registry, m, in, log);
  return in;
}

}  // namespace advpr
