#include "io/torch_file.h"

#include <caffe2/serialize/inline_container.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <unordered_map>
#include <unordered_set>

#include "core/error.h"
#include "core/file_util.h"
#include "core/output_target.h"

namespace tristereo {

std::shared_ptr<PyValue> PyValue::get(const std::string& key) const {
  if (kind != Kind::kDict) return nullptr;
  for (const auto& [k, v] : dict) {
    if (k->kind == Kind::kString && k->s == key) return v;
  }
  return nullptr;
}

std::string PyValue::describe() const {
  switch (kind) {
    case Kind::kNone:
      return "None";
    case Kind::kBool:
      return "bool";
    case Kind::kInt:
      return "int";
    case Kind::kFloat:
      return "float";
    case Kind::kString:
      return "str";
    case Kind::kBytes:
      return "bytes";
    case Kind::kTensor:
      return "tensor";
    case Kind::kList:
      return "list";
    case Kind::kTuple:
      return "tuple";
    case Kind::kDict:
      return "dict";
    case Kind::kGlobal:
      return "global " + s;
    case Kind::kObject:
      return "object " + s;
  }
  return "?";
}

namespace {

PyValuePtr make(PyValue::Kind kind) {
  auto v = std::make_shared<PyValue>();
  v->kind = kind;
  return v;
}

PyValuePtr make_int(int64_t i) {
  auto v = make(PyValue::Kind::kInt);
  v->i = i;
  return v;
}

c10::ScalarType storage_dtype(const std::string& storage_global, const std::string& path) {
  static const std::map<std::string, c10::ScalarType> kTypes = {
      {"torch.FloatStorage", c10::kFloat},  {"torch.DoubleStorage", c10::kDouble},
      {"torch.HalfStorage", c10::kHalf},    {"torch.BFloat16Storage", c10::kBFloat16},
      {"torch.LongStorage", c10::kLong},    {"torch.IntStorage", c10::kInt},
      {"torch.ShortStorage", c10::kShort},  {"torch.CharStorage", c10::kChar},
      {"torch.ByteStorage", c10::kByte},    {"torch.BoolStorage", c10::kBool},
      {"torch.UntypedStorage", c10::kByte},
  };
  auto it = kTypes.find(storage_global);
  if (it == kTypes.end()) {
    throw Error(path + ": unsupported tensor storage type " + storage_global);
  }
  return it->second;
}

std::vector<int64_t> int_tuple(const PyValue& v, const std::string& what, const std::string& path) {
  if (v.kind != PyValue::Kind::kTuple && v.kind != PyValue::Kind::kList) {
    throw Error(path + ": expected a tuple for the tensor " + what + ", found " + v.describe());
  }
  std::vector<int64_t> out;
  for (const auto& item : v.items) {
    if (item->kind != PyValue::Kind::kInt) throw Error(path + ": non-integer tensor " + what);
    out.push_back(item->i);
  }
  return out;
}

// The pickle virtual machine, for the subset of protocol 2-5 that torch.save writes.
class Unpickler {
 public:
  Unpickler(const char* data, size_t size, const TorchRecordReader& records, std::string path)
      : data_(data), size_(size), records_(records), path_(std::move(path)) {}

  // The opcodes torch.save's pickles use (Python's pickletools names them), by their byte.
  enum class Op : uint8_t {
    kProto = 0x80,
    kFrame = 0x95,
    kStop = '.',
    kMark = '(',
    kEmptyDict = '}',
    kEmptyList = ']',
    kEmptyTuple = ')',
    kEmptySet = 0x8f,
    kNone = 'N',
    kNewTrue = 0x88,
    kNewFalse = 0x89,
    kBinInt1 = 'K',
    kBinInt2 = 'M',
    kBinInt = 'J',
    kLong1 = 0x8a,
    kLong4 = 0x8b,
    kBinFloat = 'G',
    kBinUnicode = 'X',
    kShortBinUnicode = 0x8c,
    kBinUnicode8 = 0x8d,
    kBinString = 'T',
    kShortBinString = 'U',
    kBinBytes = 'B',
    kShortBinBytes = 'C',
    kBinBytes8 = 0x8e,
    kBinPut = 'q',
    kLongBinPut = 'r',
    kMemoize = 0x94,
    kBinGet = 'h',
    kLongBinGet = 'j',
    kTuple = 't',
    kTuple1 = 0x85,
    kTuple2 = 0x86,
    kTuple3 = 0x87,
    kList = 'l',
    kDict = 'd',
    kAppend = 'a',
    kAppends = 'e',
    kAddItems = 0x90,
    kSetItem = 's',
    kSetItems = 'u',
    kGlobal = 'c',
    kStackGlobal = 0x93,
    kReduce = 'R',
    kNewObj = 0x81,
    kBuild = 'b',
    kBinPersId = 'Q',
    kFrozenSet = 0x91,
  };

  // Every container the result does not hold (after a failure, all of them) is emptied before
  // it is released: pickles can build reference cycles (a list that holds itself), which
  // shared_ptr would leak, and structures nested thousands of levels deep and then dropped,
  // whose release would recurse as deep and overflow the stack (found by the fuzzer).
  ~Unpickler() {
    for (const PyValuePtr& v : created_) {
      if (kept_.count(v.get()) != 0) continue;
      v->items.clear();
      v->dict.clear();
    }
  }
  Unpickler(const Unpickler&) = delete;
  Unpickler& operator=(const Unpickler&) = delete;

  PyValuePtr run() {
    PyValuePtr result = interpret();
    check_acyclic(result);
    return result;
  }

 private:
  PyValuePtr create(PyValue::Kind kind) {
    created_.push_back(make(kind));
    return created_.back();
  }

  // torch.save never writes a structure that contains itself, and nothing could walk one; nor
  // one nested deeper than kMaxDepth (a state dict is a few levels deep), which would overflow
  // the stack of whatever walks it recursively, its destructor first.
  static constexpr size_t kMaxDepth = 1000;
  // Fills kept_ with what `root` holds.
  void check_acyclic(const PyValuePtr& root) {
    std::unordered_map<const PyValue*, int> state;  // 1: on the current path, 2: done
    std::vector<std::pair<const PyValue*, size_t>> path{{root.get(), 0}};
    state[root.get()] = 1;
    while (!path.empty()) {
      const PyValue* v = path.back().first;
      const size_t k = path.back().second++, n_items = v->items.size();
      if (k == n_items + 2 * v->dict.size()) {
        state[v] = 2;
        path.pop_back();
        if (path.empty()) {
          for (const auto& visited : state) kept_.insert(visited.first);
        }
        continue;
      }
      const auto& entry = k < n_items              ? v->items[k]
                          : (k - n_items) % 2 == 0 ? v->dict[(k - n_items) / 2].first
                                                   : v->dict[(k - n_items) / 2].second;
      if (!entry) continue;
      int& s = state[entry.get()];
      if (s == 1) throw Error(path_ + ": malformed pickle (a structure that contains itself)");
      if (s == 0) {
        s = 1;
        path.emplace_back(entry.get(), 0);
        if (path.size() > kMaxDepth) {
          throw Error(path_ + ": malformed pickle (nested more than " + std::to_string(kMaxDepth) +
                      " levels deep)");
        }
      }
    }
  }

  PyValuePtr interpret() {
    while (true) {
      const uint8_t op = read_u8();
      switch (static_cast<Op>(op)) {
        case Op::kProto:
          read_u8();
          break;
        case Op::kFrame:
          read_bytes(8);
          break;
        case Op::kStop:
          return pop();
        case Op::kMark:
          marks_.push_back(stack_.size());
          break;
        case Op::kEmptyDict:
          push(create(PyValue::Kind::kDict));
          break;
        case Op::kEmptyList:
          push(create(PyValue::Kind::kList));
          break;
        case Op::kEmptyTuple:
          push(create(PyValue::Kind::kTuple));
          break;
        case Op::kEmptySet:  // kept as a list
          push(create(PyValue::Kind::kList));
          break;
        case Op::kNone:
          push(create(PyValue::Kind::kNone));
          break;
        case Op::kNewTrue:
        case Op::kNewFalse: {
          auto v = create(PyValue::Kind::kBool);
          v->b = op == static_cast<uint8_t>(Op::kNewTrue);
          push(v);
          break;
        }
        case Op::kBinInt1:
          push(make_int(read_u8()));
          break;
        case Op::kBinInt2:
          push(make_int(read_le(2, false)));
          break;
        case Op::kBinInt:
          push(make_int(read_le(4, true)));
          break;
        case Op::kLong1:
          push(make_int(read_le(read_u8(), true)));
          break;
        case Op::kLong4:
          push(make_int(read_le(read_le(4, false), true)));
          break;
        case Op::kBinFloat: {
          uint64_t bits = 0;
          for (int k = 0; k < 8; ++k) bits = (bits << 8) | read_u8();  // big-endian
          auto v = create(PyValue::Kind::kFloat);
          std::memcpy(&v->f, &bits, sizeof(double));
          push(v);
          break;
        }
        case Op::kBinUnicode:
          push_string(PyValue::Kind::kString, read_le(4, false));
          break;
        case Op::kShortBinUnicode:
          push_string(PyValue::Kind::kString, read_u8());
          break;
        case Op::kBinUnicode8:
          push_string(PyValue::Kind::kString, read_le(8, false));
          break;
        case Op::kBinString:
          push_string(PyValue::Kind::kString, read_le(4, false));
          break;
        case Op::kShortBinString:
          push_string(PyValue::Kind::kString, read_u8());
          break;
        case Op::kBinBytes:
          push_string(PyValue::Kind::kBytes, read_le(4, false));
          break;
        case Op::kShortBinBytes:
          push_string(PyValue::Kind::kBytes, read_u8());
          break;
        case Op::kBinBytes8:
          push_string(PyValue::Kind::kBytes, read_le(8, false));
          break;
        case Op::kBinPut:
          memo_[read_u8()] = top();
          break;
        case Op::kLongBinPut:
          memo_[read_le(4, false)] = top();
          break;
        case Op::kMemoize:
          memo_[memo_.size()] = top();
          break;
        case Op::kBinGet:
          push(memo_get(read_u8()));
          break;
        case Op::kLongBinGet:
          push(memo_get(read_le(4, false)));
          break;
        case Op::kTuple:
          push(tuple_from(pop_mark()));
          break;
        case Op::kTuple1:
        case Op::kTuple2:
        case Op::kTuple3: {
          std::vector<PyValuePtr> items(op - static_cast<uint8_t>(Op::kTuple1) + 1);
          for (size_t k = items.size(); k-- > 0;) items[k] = pop();
          push(tuple_from(std::move(items)));
          break;
        }
        case Op::kList: {
          auto v = create(PyValue::Kind::kList);
          v->items = pop_mark();
          push(v);
          break;
        }
        case Op::kDict: {
          auto v = create(PyValue::Kind::kDict);
          auto items = pop_mark();
          for (size_t k = 0; k + 1 < items.size(); k += 2)
            v->dict.emplace_back(items[k], items[k + 1]);
          push(v);
          break;
        }
        case Op::kAppend: {
          auto item = pop();
          expect_list(top())->items.push_back(item);
          break;
        }
        case Op::kAppends:
        case Op::kAddItems: {
          auto items = pop_mark();
          auto& list = expect_list(top())->items;
          list.insert(list.end(), items.begin(), items.end());
          break;
        }
        case Op::kSetItem: {
          auto value = pop();
          auto key = pop();
          set_item(top(), key, value);
          break;
        }
        case Op::kSetItems: {
          auto items = pop_mark();
          for (size_t k = 0; k + 1 < items.size(); k += 2) set_item(top(), items[k], items[k + 1]);
          break;
        }
        case Op::kGlobal: {
          std::string module = read_line();
          std::string name = read_line();
          push_global(module + "." + name);
          break;
        }
        case Op::kStackGlobal: {
          auto name = pop();
          auto module = pop();
          push_global(module->s + "." + name->s);
          break;
        }
        case Op::kReduce: {
          auto args = pop();
          auto callable = pop();
          push(reduce(*callable, *args));
          break;
        }
        case Op::kNewObj: {
          auto args = pop();
          auto cls = pop();
          push(reduce(*cls, *args));
          break;
        }
        case Op::kBuild:  // object state is not needed
          pop();
          break;
        case Op::kBinPersId:
          push(load_persistent(*pop()));
          break;
        case Op::kFrozenSet: {
          auto v = create(PyValue::Kind::kList);
          v->items = pop_mark();
          push(v);
          break;
        }
        default: {
          char buf[96];
          std::snprintf(buf, sizeof buf, "unsupported pickle opcode 0x%02x at byte %zu", op,
                        pos_ - 1);
          throw Error(path_ + ": " + buf);
        }
      }
    }
  }

 private:
  [[noreturn]] void truncated() const { throw Error(path_ + ": truncated pickle (data.pkl)"); }

  uint8_t read_u8() {
    if (pos_ >= size_) truncated();
    return static_cast<uint8_t>(data_[pos_++]);
  }
  std::string read_bytes(size_t n) {
    if (n > size_ - pos_) truncated();
    std::string out(data_ + pos_, n);
    pos_ += n;
    return out;
  }
  int64_t read_le(size_t n, bool is_signed) {
    if (n > 8) throw Error(path_ + ": integer of " + std::to_string(n) + " bytes is too large");
    if (n == 0) return 0;
    uint64_t v = 0;
    for (size_t k = 0; k < n; ++k) v |= static_cast<uint64_t>(read_u8()) << (8 * k);
    if (is_signed && n < 8 && (v >> (8 * n - 1)) & 1) v |= ~uint64_t{0} << (8 * n);
    return static_cast<int64_t>(v);
  }
  std::string read_line() {
    std::string out;
    while (true) {
      const char c = static_cast<char>(read_u8());
      if (c == '\n') return out;
      out.push_back(c);
    }
  }

  void push(PyValuePtr v) { stack_.push_back(std::move(v)); }
  PyValuePtr pop() {
    if (stack_.empty() || (!marks_.empty() && stack_.size() <= marks_.back())) {
      throw Error(path_ + ": malformed pickle (stack underflow at byte " + std::to_string(pos_) +
                  ")");
    }
    auto v = stack_.back();
    stack_.pop_back();
    return v;
  }
  PyValuePtr top() {
    if (stack_.empty()) throw Error(path_ + ": malformed pickle (empty stack)");
    return stack_.back();
  }
  std::vector<PyValuePtr> pop_mark() {
    if (marks_.empty()) throw Error(path_ + ": malformed pickle (no mark)");
    const size_t mark = marks_.back();
    marks_.pop_back();
    std::vector<PyValuePtr> items(stack_.begin() + static_cast<std::ptrdiff_t>(mark), stack_.end());
    stack_.resize(mark);
    return items;
  }
  PyValuePtr memo_get(int64_t key) {
    auto it = memo_.find(key);
    if (it == memo_.end()) throw Error(path_ + ": malformed pickle (unknown memo entry)");
    return it->second;
  }
  void push_string(PyValue::Kind kind, int64_t n) {
    auto v = make(kind);
    v->s = read_bytes(static_cast<size_t>(n));
    push(v);
  }
  void push_global(std::string name) {
    auto v = create(PyValue::Kind::kGlobal);
    v->s = std::move(name);
    push(v);
  }
  PyValuePtr tuple_from(std::vector<PyValuePtr> items) {
    auto v = create(PyValue::Kind::kTuple);
    v->items = std::move(items);
    return v;
  }
  PyValuePtr expect_list(const PyValuePtr& v) {
    if (v->kind != PyValue::Kind::kList) {
      throw Error(path_ + ": malformed pickle (append to " + v->describe() + ")");
    }
    return v;
  }
  void set_item(const PyValuePtr& target, const PyValuePtr& key, const PyValuePtr& value) {
    if (target->kind == PyValue::Kind::kObject) return;  // e.g. a subclass of dict we ignore
    if (target->kind != PyValue::Kind::kDict) {
      throw Error(path_ + ": malformed pickle (setitem on " + target->describe() + ")");
    }
    for (auto& [k, v] : target->dict) {
      if (k->kind == key->kind && k->s == key->s && k->i == key->i &&
          (k->kind == PyValue::Kind::kString || k->kind == PyValue::Kind::kInt)) {
        v = value;
        return;
      }
    }
    target->dict.emplace_back(key, value);
  }

  PyValuePtr reduce(const PyValue& callable, const PyValue& args) {
    const std::string& f = callable.s;
    const auto& a = args.items;
    if (callable.kind != PyValue::Kind::kGlobal) {
      throw Error(path_ + ": malformed pickle (call of " + callable.describe() + ")");
    }
    if (f == "collections.OrderedDict" || f == "builtins.dict") return create(PyValue::Kind::kDict);
    if (f == "torch._utils._rebuild_tensor_v2" || f == "torch._utils._rebuild_tensor") {
      if (a.size() < 4 || a[0]->kind != PyValue::Kind::kTensor) {
        throw Error(path_ + ": malformed tensor record");
      }
      const int64_t offset = a[1]->i;
      const auto sizes = int_tuple(*a[2], "size", path_);
      const auto strides = int_tuple(*a[3], "stride", path_);
      auto v = create(PyValue::Kind::kTensor);
      try {  // LibTorch checks the view against its storage
        v->tensor = a[0]->tensor.as_strided(sizes, strides, offset);
      } catch (const c10::Error& e) {
        throw Error(path_ + ": tensor record out of its storage's bounds (" +
                    e.what_without_backtrace() + ")");
      }
      return v;
    }
    if (f == "torch._utils._rebuild_parameter" ||
        f == "torch._utils._rebuild_parameter_with_state" ||
        f == "torch.jit._pickle.restore_type_tag" || f.rfind("torch.jit._pickle.build_", 0) == 0) {
      if (a.empty()) throw Error(path_ + ": malformed call of " + f);
      return a[0];
    }
    if (f.rfind("torch._utils._rebuild_", 0) == 0) {
      throw Error(path_ + ": unsupported tensor kind (" + f + "); save dense tensors");
    }
    // Anything else (argparse.Namespace, numpy scalars, ...) is kept opaque.
    auto v = create(PyValue::Kind::kObject);
    v->s = f;
    v->items = a;
    return v;
  }

  PyValuePtr load_persistent(const PyValue& pid) {
    // ('storage', storage_type, key, location, numel)
    if (pid.kind != PyValue::Kind::kTuple || pid.items.size() < 5 || pid.items[0]->s != "storage") {
      throw Error(path_ + ": unsupported persistent id in pickle");
    }
    const std::string key = pid.items[2]->s;
    auto cached = storages_.find(key);
    if (cached == storages_.end()) {
      const c10::ScalarType dtype = storage_dtype(pid.items[1]->s, path_);
      const int64_t numel = pid.items[4]->i;
      const std::string record = "data/" + key;
      std::vector<uint8_t> bytes;
      if (!records_(record, bytes)) {
        throw Error(path_ + ": tensor data record '" + record + "' is missing from the archive");
      }
      const size_t element = c10::elementSize(dtype);
      if (numel < 0 || static_cast<size_t>(numel) > bytes.size() / element) {
        throw Error(path_ + ": tensor data record '" + record + "' holds " +
                    std::to_string(bytes.size()) + " bytes, not the " + std::to_string(numel) +
                    " elements of " + std::to_string(element) + " bytes its storage names");
      }
      torch::Tensor storage = torch::empty({numel}, torch::TensorOptions().dtype(dtype));
      if (numel > 0) {  // an empty storage has no data pointer to copy to
        std::memcpy(storage.data_ptr(), bytes.data(), static_cast<size_t>(numel) * element);
      }
      cached = storages_.emplace(key, storage).first;
    }
    auto v = create(PyValue::Kind::kTensor);
    v->tensor = cached->second;
    return v;
  }

  const char* data_;
  size_t size_;
  size_t pos_ = 0;
  const TorchRecordReader& records_;
  std::string path_;
  std::vector<PyValuePtr> stack_;
  std::vector<size_t> marks_;
  std::unordered_map<int64_t, PyValuePtr> memo_;
  std::unordered_map<std::string, torch::Tensor> storages_;
  std::vector<PyValuePtr> created_;
  std::unordered_set<const PyValue*> kept_;  // what the result holds (check_acyclic)
};

}  // namespace

PyValuePtr read_torch_file(const std::string& path) {
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw Error(path + ": cannot open file");
    note_input(path);
    char magic[2] = {0, 0};
    probe.read(magic, 2);
    if (magic[0] != 'P' || magic[1] != 'K') {
      throw Error(path +
                  ": not a zip-format torch.save file (the legacy format of PyTorch < 1.6 "
                  "is not supported; re-save it with a recent torch.save)");
    }
  }
  std::unique_ptr<caffe2::serialize::PyTorchStreamReader> archive;
  try {
    archive = std::make_unique<caffe2::serialize::PyTorchStreamReader>(path);
  } catch (const c10::Error& e) {
    throw Error(path + ": unreadable zip archive: " + e.what_without_backtrace());
  }
  if (!archive->hasRecord("data.pkl")) throw Error(path + ": archive has no data.pkl");
  auto [data, size] = archive->getRecord("data.pkl");
  const TorchRecordReader records = [&](const std::string& record, std::vector<uint8_t>& bytes) {
    if (!archive->hasRecord(record)) return false;
    auto [ptr, nbytes] = archive->getRecord(record);
    const auto* begin = static_cast<const uint8_t*>(ptr.get());
    bytes.assign(begin, begin + nbytes);
    return true;
  };
  return unpickle_torch_file(static_cast<const char*>(data.get()), size, records, path);
}

PyValuePtr unpickle_torch_file(const char* data, size_t size, const TorchRecordReader& records,
                               const std::string& name) {
  Unpickler unpickler(data, size, records, name);
  return unpickler.run();
}

void write_torch_file(const std::string& path, const torch::IValue& value) {
  const std::vector<char> bytes = torch::pickle_save(value);
  write_file_atomically(path, bytes.data(), bytes.size());
}

}  // namespace tristereo
