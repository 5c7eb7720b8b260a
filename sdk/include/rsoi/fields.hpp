#pragma once
/// @file
/// One description per message type. A message struct lists its fields once, with RSOI_FIELDS
/// (inside the struct) or RSOI_DESCRIBE_FIELDS (beside it, for a struct you cannot edit); every
/// per-type concern — CSV, JSON, finiteness, equality, conformance samples, the DDS wire
/// conversion, the ROS 2 mapping — walks that list instead of naming the fields again.
///
/// Two views of the same list:
///  - compile time: ForEachField(message, visitor) calls visitor(name, field) for each field, for
///    template code that knows the type;
///  - run time: DescriptionOf<T>() is a type-erased tree (ValueDescription) the SDK's generic
///    algorithms walk for values whose C++ type the caller cannot name (TypeOps::description).
///
/// ```
/// struct Wrench {
///   RSOI_MESSAGE_TYPE("rsoi.msg.Wrench", 1);
///   Header header;
///   Eigen::Vector3d force = Eigen::Vector3d::Zero();
///   Eigen::Vector3d torque = Eigen::Vector3d::Zero();
///   RSOI_FIELDS(Wrench, header, force, torque);
/// };
/// ```
///
/// Field types a description understands: bool, the fixed-width integers, float, double,
/// std::string, enumerations with an RsoiDescribeEnum (below), fixed-size Eigen matrices and
/// quaternions, std::array, std::vector, std::shared_ptr<const T> (a shared, immutable payload:
/// rendered as sizes in CSV and in summary JSON) and structs that are themselves described.

#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rsoi::msg {
struct Header;
}  // namespace rsoi::msg

namespace rsoi {

/// What a described value is.
enum class ValueKind : std::uint8_t {
  kBool,
  kInt8,
  kUInt8,
  kInt16,
  kUInt16,
  kInt32,
  kUInt32,
  kInt64,
  kUInt64,
  kFloat32,
  kFloat64,
  kString,    ///< std::string
  kEnum,      ///< an enumeration over an unsigned 8-bit underlying type, enumerators 0..n-1
  kArray,     ///< fixed count of one element type (Eigen vector/matrix/quaternion, std::array)
  kSequence,  ///< std::vector
  kShared,    ///< std::shared_ptr<const T>: a shared immutable payload
  kStruct,    ///< a described struct (a message, Header, PointCloudData, ...)
};

constexpr bool IsScalar(ValueKind k) { return k <= ValueKind::kFloat64; }
constexpr bool IsFloating(ValueKind k) { return k == ValueKind::kFloat32 || k == ValueKind::kFloat64; }

struct FieldDescription;

/// Type-erased description of one value type. Accessors take a pointer to a value of this type.
/// Instances are static and immutable; they live in the library that instantiated them.
struct ValueDescription {
  ValueKind kind = ValueKind::kStruct;
  /// Scalars: the C++ name ("double"); structs: the name given to RSOI_FIELDS; enums: the enum's.
  const char* name = "";
  std::size_t size = 0;   ///< sizeof
  std::size_t align = 0;  ///< alignof

  // kEnum
  const std::string_view* enumerators = nullptr;  ///< names, by value
  std::size_t enumerator_count = 0;
  std::uint8_t unknown_as = 0;  ///< the value an out-of-range one reads as (the safe one)

  // kArray, kSequence, kShared: the element (pointee) type
  const ValueDescription* element = nullptr;
  // kArray
  std::size_t count = 0;
  const char* const* component_names = nullptr;  ///< "x", "y", ... or nullptr ("[i]")
  bool unit_quaternion = false;                  ///< an Eigen::Quaternion (coefficients x y z w)
  // kArray and kSequence: element i (no bounds check)
  void* (*element_at)(void* self, std::size_t i) = nullptr;
  // kSequence
  std::size_t (*length)(const void* self) = nullptr;
  void (*resize)(void* self, std::size_t n) = nullptr;

  // kShared
  const void* (*pointee)(const void* self) = nullptr;  ///< nullptr when empty
  /// Replaces the payload by a new default-constructed one and returns it for filling. The
  /// caller fills it before anyone else can see it (the payload is immutable afterwards).
  void* (*reset)(void* self) = nullptr;
  /// A default-constructed payload, for writers that must render an empty one.
  const void* (*empty_pointee)() = nullptr;

  // kStruct
  const FieldDescription* fields = nullptr;
  std::size_t field_count = 0;
  bool is_header = false;  ///< rsoi::msg::Header, rendered specially by CSV

  /// When the value is a scalar or a fixed array of scalars without padding: that scalar's kind
  /// and how many of them (so a std::vector of it is one contiguous run of scalars); otherwise
  /// flat_count is 0.
  ValueKind flat_kind = ValueKind::kStruct;
  std::size_t flat_count = 0;
};

/// One field of a described struct.
struct FieldDescription {
  const char* name;
  const ValueDescription* type;
  void* (*get)(void* self);  ///< the field inside a value of the struct
};

/// The enumerators of an enumeration (by value 0..N-1) and the one an unknown value reads as.
/// Describe an enum with a constexpr function found by argument-dependent lookup:
/// `constexpr rsoi::EnumNames<4> RsoiDescribeEnum(State) { return {{"A", "B", "C", "D"}, 3}; }`
template <std::size_t N>
struct EnumNames {
  std::array<std::string_view, N> names;
  std::uint8_t unknown_as = 0;
};

namespace detail {

template <class T>
concept HasMemberFields = requires {
  T::RsoiVisitFields([]<auto>(const char*){});
};
template <class T>
concept HasFreeFields = requires {
  RsoiVisitFields(static_cast<T*>(nullptr), []<auto>(const char*){});
};
template <class E>
concept DescribedEnum = std::is_enum_v<E> && requires {
  RsoiDescribeEnum(E{});
};

template <class T>
struct IsStdVector : std::false_type {};
template <class E, class A>
struct IsStdVector<std::vector<E, A>> : std::true_type {};
template <class T>
struct IsStdArray : std::false_type {};
template <class E, std::size_t N>
struct IsStdArray<std::array<E, N>> : std::true_type {};
template <class T>
struct IsSharedConst : std::false_type {};
template <class E>
struct IsSharedConst<std::shared_ptr<const E>> : std::true_type {};
template <class T>
struct IsQuaternion : std::false_type {};
template <class S, int O>
struct IsQuaternion<Eigen::Quaternion<S, O>> : std::true_type {};
template <class T>
concept FixedEigen = std::is_base_of_v<Eigen::MatrixBase<T>, T> && T::SizeAtCompileTime != Eigen::Dynamic;

}  // namespace detail

/// True when T has a field list.
template <class T>
concept Described = detail::HasMemberFields<T> || detail::HasFreeFields<T>;

/// Calls `visitor.template operator()<&T::field>("field")` for every field of T, in order.
template <Described T, class Visitor>
constexpr void VisitFieldPointers(Visitor&& visitor) {
  if constexpr (detail::HasMemberFields<T>) {
    T::RsoiVisitFields(visitor);
  } else {
    RsoiVisitFields(static_cast<T*>(nullptr), visitor);
  }
}

/// Calls visitor(name, field) for every field of `message` (const or not), in order.
template <class T, class Visitor>
requires Described<std::remove_const_t<T>>
constexpr void ForEachField(T& message, Visitor&& visitor) {
  VisitFieldPointers<std::remove_const_t<T>>([&]<auto kMember>(const char* name) { visitor(name, message.*kMember); });
}

/// Number of fields of T.
template <Described T>
constexpr std::size_t FieldCount() {
  std::size_t n = 0;
  VisitFieldPointers<T>([&]<auto>(const char*) { ++n; });
  return n;
}

template <class T>
const ValueDescription& DescriptionOf();

namespace detail {

template <class S>
constexpr ValueKind ScalarKind() {
  if constexpr (std::is_same_v<S, bool>)
    return ValueKind::kBool;
  else if constexpr (std::is_same_v<S, std::int8_t>)
    return ValueKind::kInt8;
  else if constexpr (std::is_same_v<S, std::uint8_t>)
    return ValueKind::kUInt8;
  else if constexpr (std::is_same_v<S, std::int16_t>)
    return ValueKind::kInt16;
  else if constexpr (std::is_same_v<S, std::uint16_t>)
    return ValueKind::kUInt16;
  else if constexpr (std::is_same_v<S, std::int32_t>)
    return ValueKind::kInt32;
  else if constexpr (std::is_same_v<S, std::uint32_t>)
    return ValueKind::kUInt32;
  else if constexpr (std::is_same_v<S, std::int64_t>)
    return ValueKind::kInt64;
  else if constexpr (std::is_same_v<S, std::uint64_t>)
    return ValueKind::kUInt64;
  else if constexpr (std::is_same_v<S, float>)
    return ValueKind::kFloat32;
  else if constexpr (std::is_same_v<S, double>)
    return ValueKind::kFloat64;
  else
    static_assert(sizeof(S) == 0, "not a describable scalar (use a fixed-width integer type)");
}

template <class S>
constexpr const char* ScalarName() {
  if constexpr (std::is_same_v<S, bool>)
    return "bool";
  else if constexpr (std::is_same_v<S, std::int8_t>)
    return "int8";
  else if constexpr (std::is_same_v<S, std::uint8_t>)
    return "uint8";
  else if constexpr (std::is_same_v<S, std::int16_t>)
    return "int16";
  else if constexpr (std::is_same_v<S, std::uint16_t>)
    return "uint16";
  else if constexpr (std::is_same_v<S, std::int32_t>)
    return "int32";
  else if constexpr (std::is_same_v<S, std::uint32_t>)
    return "uint32";
  else if constexpr (std::is_same_v<S, std::int64_t>)
    return "int64";
  else if constexpr (std::is_same_v<S, std::uint64_t>)
    return "uint64";
  else if constexpr (std::is_same_v<S, float>)
    return "float32";
  else
    return "float64";
}

inline constexpr const char* kXyzw[] = {"x", "y", "z", "w"};

inline void SetFlat(ValueDescription& d) {
  if (IsScalar(d.kind)) {
    d.flat_kind = d.kind;
    d.flat_count = 1;
  } else if (d.kind == ValueKind::kArray && d.element->flat_count == 1 && d.size == d.count * d.element->size) {
    d.flat_kind = d.element->kind;
    d.flat_count = d.count;
  }
}

template <class T>
ValueDescription MakeDescription() {
  ValueDescription d;
  d.size = sizeof(T);
  d.align = alignof(T);
  if constexpr (std::is_arithmetic_v<T>) {
    d.kind = ScalarKind<T>();
    d.name = ScalarName<T>();
  } else if constexpr (std::is_same_v<T, std::string>) {
    d.kind = ValueKind::kString;
    d.name = "string";
  } else if constexpr (std::is_enum_v<T>) {
    static_assert(DescribedEnum<T>, "describe the enumeration with RsoiDescribeEnum (rsoi/fields.hpp)");
    static_assert(std::is_same_v<std::underlying_type_t<T>, std::uint8_t>, "described enums are uint8-based");
    static constexpr auto kNames = RsoiDescribeEnum(T{});
    d.kind = ValueKind::kEnum;
    d.name = "enum";
    d.enumerators = kNames.names.data();
    d.enumerator_count = kNames.names.size();
    d.unknown_as = kNames.unknown_as;
  } else if constexpr (IsQuaternion<T>::value) {
    using S = typename T::Scalar;
    d.kind = ValueKind::kArray;
    d.name = "quaternion";
    d.element = &DescriptionOf<S>();
    d.count = 4;
    d.component_names = kXyzw;
    d.unit_quaternion = true;
    d.element_at = [](void* self, std::size_t i) -> void* { return static_cast<T*>(self)->coeffs().data() + i; };
  } else if constexpr (FixedEigen<T>) {
    using S = typename T::Scalar;
    d.kind = ValueKind::kArray;
    d.name = "matrix";
    d.element = &DescriptionOf<S>();
    d.count = static_cast<std::size_t>(T::SizeAtCompileTime);
    if constexpr ((T::ColsAtCompileTime == 1 || T::RowsAtCompileTime == 1) && T::SizeAtCompileTime <= 4) {
      d.component_names = kXyzw;
    }
    d.element_at = [](void* self, std::size_t i) -> void* { return static_cast<T*>(self)->data() + i; };
  } else if constexpr (IsStdArray<T>::value) {
    using E = typename T::value_type;
    d.kind = ValueKind::kArray;
    d.name = "array";
    d.element = &DescriptionOf<E>();
    d.count = std::tuple_size_v<T>;
    d.element_at = [](void* self, std::size_t i) -> void* { return static_cast<T*>(self)->data() + i; };
  } else if constexpr (IsStdVector<T>::value) {
    using E = typename T::value_type;
    static_assert(!std::is_same_v<E, bool>, "std::vector<bool> has no addressable elements; use uint8_t");
    d.kind = ValueKind::kSequence;
    d.name = "sequence";
    d.element = &DescriptionOf<E>();
    d.element_at = [](void* self, std::size_t i) -> void* { return static_cast<T*>(self)->data() + i; };
    d.length = [](const void* self) { return static_cast<const T*>(self)->size(); };
    d.resize = [](void* self, std::size_t n) { static_cast<T*>(self)->resize(n); };
  } else if constexpr (IsSharedConst<T>::value) {
    using E = typename T::element_type;
    using M = std::remove_const_t<E>;
    d.kind = ValueKind::kShared;
    d.name = "shared";
    d.element = &DescriptionOf<M>();
    d.pointee = [](const void* self) -> const void* { return static_cast<const T*>(self)->get(); };
    d.reset = [](void* self) -> void* {
      auto fresh = std::make_shared<M>();
      M* raw = fresh.get();
      *static_cast<T*>(self) = std::move(fresh);
      return raw;
    };
    d.empty_pointee = []() -> const void* {
      static const M kEmpty{};
      return &kEmpty;
    };
  } else if constexpr (Described<T>) {
    static const auto kFields = [] {
      std::array<FieldDescription, FieldCount<T>()> fields{};
      std::size_t i = 0;
      VisitFieldPointers<T>([&]<auto kMember>(const char* name) {
        using M = std::remove_cvref_t<decltype(std::declval<T&>().*kMember)>;
        fields[i++] = FieldDescription{name, &DescriptionOf<M>(),
                                       [](void* self) -> void* { return &(static_cast<T*>(self)->*kMember); }};
      });
      return fields;
    }();
    d.kind = ValueKind::kStruct;
    if constexpr (requires { T::RsoiStructName(); }) {
      d.name = T::RsoiStructName();
    } else {
      d.name = RsoiStructName(static_cast<T*>(nullptr));
    }
    d.is_header = std::is_same_v<T, msg::Header>;
    d.fields = kFields.data();
    d.field_count = kFields.size();
  } else {
    static_assert(sizeof(T) == 0, "this field type has no description: give it RSOI_FIELDS or use a supported type");
  }
  SetFlat(d);
  return d;
}

}  // namespace detail

/// The run-time description of T (static; one per library that asks).
template <class T>
const ValueDescription& DescriptionOf() {
  static const ValueDescription kDescription = detail::MakeDescription<T>();
  return kDescription;
}

}  // namespace rsoi

// --- the field-list macros --------------------------------------------------------------------

#define RSOI_DETAIL_PARENS ()
#define RSOI_DETAIL_EXPAND(...) \
  RSOI_DETAIL_EXPAND4(RSOI_DETAIL_EXPAND4(RSOI_DETAIL_EXPAND4(RSOI_DETAIL_EXPAND4(__VA_ARGS__))))
#define RSOI_DETAIL_EXPAND4(...) \
  RSOI_DETAIL_EXPAND3(RSOI_DETAIL_EXPAND3(RSOI_DETAIL_EXPAND3(RSOI_DETAIL_EXPAND3(__VA_ARGS__))))
#define RSOI_DETAIL_EXPAND3(...) \
  RSOI_DETAIL_EXPAND2(RSOI_DETAIL_EXPAND2(RSOI_DETAIL_EXPAND2(RSOI_DETAIL_EXPAND2(__VA_ARGS__))))
#define RSOI_DETAIL_EXPAND2(...) \
  RSOI_DETAIL_EXPAND1(RSOI_DETAIL_EXPAND1(RSOI_DETAIL_EXPAND1(RSOI_DETAIL_EXPAND1(__VA_ARGS__))))
#define RSOI_DETAIL_EXPAND1(...) __VA_ARGS__
#define RSOI_DETAIL_FOR_EACH(macro, ...) __VA_OPT__(RSOI_DETAIL_EXPAND(RSOI_DETAIL_FOR_EACH_HELPER(macro, __VA_ARGS__)))
#define RSOI_DETAIL_FOR_EACH_HELPER(macro, a1, ...) \
  macro(a1) __VA_OPT__(RSOI_DETAIL_FOR_EACH_AGAIN RSOI_DETAIL_PARENS(macro, __VA_ARGS__))
#define RSOI_DETAIL_FOR_EACH_AGAIN() RSOI_DETAIL_FOR_EACH_HELPER
#define RSOI_DETAIL_FIELD(f) rsoi_visitor.template operator()<&RsoiSelf::f>(#f);

/// The field list of a struct, written inside it after its members: RSOI_FIELDS(Wrench, header,
/// force, torque). Every member that matters must be listed, in declaration order (the DDS wire
/// layout follows this order); a test in the SDK checks the standard types list all of theirs.
#define RSOI_FIELDS(Type, ...)                                        \
  static constexpr const char* RsoiStructName() { return #Type; }     \
  template <class RsoiVisitor>                                        \
  static constexpr void RsoiVisitFields(RsoiVisitor&& rsoi_visitor) { \
    using RsoiSelf = Type;                                            \
    RSOI_DETAIL_FOR_EACH(RSOI_DETAIL_FIELD, __VA_ARGS__)              \
  }                                                                   \
  static_assert(true)

/// The field list of a struct you cannot edit, at namespace scope in the struct's namespace.
/// (RsoiStructName is then the name as written here.)
#define RSOI_DESCRIBE_FIELDS(Type, ...)                               \
  constexpr const char* RsoiStructName(Type*) { return #Type; }       \
  template <class RsoiVisitor>                                        \
  constexpr void RsoiVisitFields(Type*, RsoiVisitor&& rsoi_visitor) { \
    using RsoiSelf = Type;                                            \
    RSOI_DETAIL_FOR_EACH(RSOI_DETAIL_FIELD, __VA_ARGS__)              \
  }                                                                   \
  static_assert(true)
