#include "Partition.hpp"

namespace msflow {

const Partition& wholeCell() {
    static const Partition whole;
    return whole;
}

void Partition::refresh(std::vector<double>& inner) const {
    if (!exchange) return;
    if (innerOf.empty()) {
        exchange->refresh(inner);
        return;
    }
    std::vector<double> caller(inner.size());
    for (size_t j = 0; j < caller.size(); ++j) caller[j] = inner[size_t(innerOf[j])];
    exchange->refresh(caller);
    for (size_t j = 0; j < caller.size(); ++j) inner[size_t(innerOf[j])] = caller[j];
}

void Partition::refresh(std::vector<unsigned char>& inner) const {
    if (!exchange) return;
    std::vector<double> values(inner.begin(), inner.end());
    refresh(values);
    for (size_t i = 0; i < inner.size(); ++i) inner[i] = values[i] != 0;
}

double Partition::sum(double value) const {
    std::vector<double> v{value};
    sum(v);
    return v[0];
}

double Partition::max(double value) const {
    std::vector<double> v{value};
    max(v);
    return v[0];
}

}  // namespace msflow
