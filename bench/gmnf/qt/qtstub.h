// Stand-ins for the few Qt containers that GuidedDenoising's parameterset.h
// uses (QString, QStringList, QVariant, QMap, QVector, QList), so that its
// algorithms compile unmodified with g++ and no Qt. Only what the reference
// code calls is here. Part of bench/gmnf.sh; not compiled into meshfilter.
#ifndef MESHFILTER_QTSTUB_H
#define MESHFILTER_QTSTUB_H
#include <map>
#include <string>
#include <vector>

class QString : public std::string {
public:
    QString() {}
    QString(const char *s) : std::string(s) {}
    QString(const std::string &s) : std::string(s) {}
};

class QStringList : public std::vector<QString> {};

class QVariant {
public:
    QVariant() : number_(0.0) {}
    QVariant(bool b) : number_(b ? 1.0 : 0.0) {}
    QVariant(int i) : number_(i) {}
    QVariant(double d) : number_(d) {}
    QVariant(const QStringList &l) : number_(0.0), list_(l) {}
    bool toBool() const { return number_ != 0.0; }
    int toInt() const { return static_cast<int>(number_); }
    double toDouble() const { return number_; }
    QStringList toStringList() const { return list_; }
private:
    double number_;
    QStringList list_;
};

template <class K, class V> class QMap : public std::map<K, V> {
public:
    bool contains(const K &k) const { return this->find(k) != this->end(); }
    V value(const K &k) const {
        auto it = this->find(k);
        return it == this->end() ? V() : it->second;
    }
    void insert(const K &k, const V &v) { (*this)[k] = v; }
};

template <class T> class QVector : public std::vector<T> {};
template <class T> class QList : public std::vector<T> {};
#endif
