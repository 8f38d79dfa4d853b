#include "nearfield/cancel.h"

namespace nearfield {

namespace {
thread_local const std::atomic<bool>* t_flag = nullptr;
}

CancelScope::CancelScope(const std::atomic<bool>& flag) noexcept : m_previous(t_flag) {
    t_flag = &flag;
}

CancelScope::~CancelScope() { t_flag = m_previous; }

const std::atomic<bool>* current_cancel_flag() noexcept { return t_flag; }

}  // namespace nearfield
