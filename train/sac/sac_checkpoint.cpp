#include "sac/sac_checkpoint.hpp"

namespace evade::sac {

namespace {

void put_mat(const Mat<float>& m, BinaryWriter* w) {
  w->put_array(m.data(), static_cast<size_t>(m.size()));
}
void get_mat(Mat<float>* m, BinaryReader* r) {
  r->get_array(m->data(), static_cast<size_t>(m->size()));
}
void put_vec(const Vec<float>& v, BinaryWriter* w) {
  w->put_array(v.data(), static_cast<size_t>(v.size()));
}
void get_vec(Vec<float>* v, BinaryReader* r) {
  r->get_array(v->data(), static_cast<size_t>(v->size()));
}

void save_mlp(const Mlp<float>& net, BinaryWriter* w) {
  for (const Linear<float>& l : net.layers) {
    put_mat(l.W, w);
    put_vec(l.b, w);
  }
}
void load_mlp(Mlp<float>* net, BinaryReader* r) {
  for (Linear<float>& l : net->layers) {
    get_mat(&l.W, r);
    get_vec(&l.b, r);
  }
}

void save_adam(const Adam<float>& a, BinaryWriter* w) {
  const Adam<float>& m = a;
  w->put(m.t());
  for (size_t i = 0; i < m.mW().size(); ++i) {
    put_mat(m.mW()[i], w);
    put_mat(m.vW()[i], w);
    put_vec(m.mb()[i], w);
    put_vec(m.vb()[i], w);
  }
}
void load_adam(Adam<float>* a, BinaryReader* r) {
  a->t() = r->get<long>();
  for (size_t i = 0; i < a->mW().size(); ++i) {
    get_mat(&a->mW()[i], r);
    get_mat(&a->vW()[i], r);
    get_vec(&a->mb()[i], r);
    get_vec(&a->vb()[i], r);
  }
}

}  // namespace

void save_agent(const SacAgent<float>& agent, BinaryWriter* w) {
  for (const Mlp<float>* net : {&agent.actor_latent, &agent.actor_head, &agent.q1, &agent.q2,
                                &agent.q1_target, &agent.q2_target})
    save_mlp(*net, w);
  for (const Adam<float>* opt : {&agent.latent_opt, &agent.head_opt, &agent.q1_opt, &agent.q2_opt})
    save_adam(*opt, w);
  w->put(agent.log_alpha);
  w->put(agent.alpha_opt);
}

void load_agent(SacAgent<float>* agent, BinaryReader* r) {
  for (Mlp<float>* net : {&agent->actor_latent, &agent->actor_head, &agent->q1, &agent->q2,
                          &agent->q1_target, &agent->q2_target})
    load_mlp(net, r);
  for (Adam<float>* opt : {&agent->latent_opt, &agent->head_opt, &agent->q1_opt, &agent->q2_opt})
    load_adam(opt, r);
  agent->log_alpha = r->get<double>();
  r->get_into(&agent->alpha_opt);
}

}  // namespace evade::sac
